#!/usr/bin/python3
"""Global localization trials (issue "lost and found"): the simulated robot
starts at a seeded random pose on the ground with room for it (`--start
random`) and drives an auto route from there, and the filter is told
nothing (`--global`); `global_converged_s` is the data time until its
estimate is under 0.3 m and 0.1 rad for the rest of the run. One trial per
seed and sensor set; writes OUT/<sensors>/seed_N.json, OUT/summary.json and
OUT/summary.md:

    bench/kidnap/global_trials.py OUT --world WORLD --trials 50 --seed 200 \\
        --sensors 2d,3d 3d 2d

INCLINE (the CLI) defaults to the build folder next to this script.
"""
import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
BUILD = os.path.join(HERE, "..", "..", "build")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--world", default="builtin")
    ap.add_argument("--trials", type=int, default=50)
    ap.add_argument("--seed", type=int, default=200)
    ap.add_argument("--sensors", nargs="+", default=["2d,3d", "3d", "2d"])
    ap.add_argument("--route-m", type=float, default=25.0, help="auto route length")
    ap.add_argument("--within", type=float, default=15.0, help="converged within, s of data")
    ap.add_argument("--extra", default="", help="more evaluate arguments, one string")
    args = ap.parse_args()
    if args.trials < 1:
        ap.error("--trials must be >= 1")
    cli = os.environ.get("INCLINE", os.path.join(BUILD, "bindings", "incline"))
    summary = {}
    lines = [f"# Global localization trials: {args.world}", "",
             f"{args.trials} trials per sensor set, seeds {args.seed}..{args.seed + args.trials - 1}, "
             f"auto routes of {args.route_m:.0f} m from a random start; converged = under 0.3 m "
             f"and 0.1 rad for the rest of the run.", "",
             "| sensors | converged within 15 s | median s | never | first search ms "
             "| false confidence (claimed) | Eq. 9 good while off |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for sensors in args.sensors:
        folder = os.path.join(args.out, sensors.replace(",", "+"))
        os.makedirs(folder, exist_ok=True)
        rows = []
        for i in range(args.trials):
            seed = args.seed + i
            out = os.path.join(folder, f"seed_{seed}.json")
            if not os.path.exists(out):
                print(f"{sensors} trial {i + 1}/{args.trials}: seed {seed}", file=sys.stderr,
                      flush=True)
                cmd = [cli, "evaluate", "--world", args.world, "--route", f"auto:{args.route_m}",
                       "--start", "random", "--global", "--sensors", sensors, "--seed",
                       str(seed), "--settle", "0", "--json", out, "--quiet"] + args.extra.split()
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            with open(out) as f:
                j = json.load(f)
            rows.append({"seed": seed, "converged_s": j["global_converged_s"],
                         "start_pose": j["start_pose"],
                         "search_ms": j["replay"]["first_search_ms"],
                         "recoveries": j["replay"]["recoveries"],
                         "false_confidence": j["false_confidence"],
                         "false_good_quality": j["false_good_quality"],
                         "estimates": j["replay"]["corrections"],
                         "duration_s": j["replay"]["duration_s"]})
        ok = [r for r in rows if r["converged_s"] is not None and r["converged_s"] <= args.within]
        done = sorted(r["converged_s"] for r in rows if r["converged_s"] is not None)
        wrong = sum(r["false_confidence"] * r["estimates"] for r in rows)
        fitted = sum(r["false_good_quality"] * r["estimates"] for r in rows)
        total = sum(r["estimates"] for r in rows)
        s = {"trials": len(rows), "converged_within": len(ok) / len(rows),
             "median_s": done[len(done) // 2] if done else None,
             "never": sum(r["converged_s"] is None for r in rows),
             "search_ms_mean": sum(r["search_ms"] for r in rows) / len(rows),
             "false_confidence": wrong / total if total else None,
             "false_good_quality": fitted / total if total else None, "rows": rows}
        summary[sensors] = s
        median = "-" if s["median_s"] is None else f"{s['median_s']:.2f}"
        lines.append(f"| {sensors} | {100 * s['converged_within']:.0f} % | {median} "
                     f"| {s['never']} | {s['search_ms_mean']:.0f} "
                     f"| {100 * s['false_confidence']:.2f} % "
                     f"| {100 * s['false_good_quality']:.2f} % |")
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump({"summary": summary, "args": vars(args)}, f, indent=2)
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
