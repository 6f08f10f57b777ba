#!/usr/bin/python3
"""Localization on a map of two levels (issue "lost and found": maps with
several levels): the bridge world of bridge_world.py, its three routes
crossing the road under the deck and the deck over it, each sensor set.
Tracking runs start 0.3 m / 0.1 rad off (`incline evaluate` defaults);
global runs are told nothing (`--global`). One run per route, sensor set,
mode and seed; writes OUT/world/ (the world and routes), OUT/runs/*.json,
OUT/summary.json and OUT/summary.md:

    bench/levels/trials.py OUT --seeds 2 --seed 1 --sensors 2d,3d 3d 2d

The 3D error includes z: a filter on the wrong level is 2.5 m off in it
and not in the 2D error. INCLINE (the CLI) defaults to the build folder.
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
BUILD = os.path.join(HERE, "..", "..", "build")
sys.path.insert(0, HERE)
import bridge_world  # noqa: E402


def run(cli, world, route, sensors, seed, mode, out, extra):
    if os.path.exists(out):
        return
    cmd = [cli, "evaluate", "--world", world, "--route", route, "--sensors", sensors,
           "--seed", str(seed), "--json", out, "--quiet"] + extra
    if mode == "global":
        cmd += ["--global", "--settle", "0"]
    print(" ".join(cmd[1:]), file=sys.stderr, flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--seeds", type=int, default=2, help="seeds per route, sensor set and mode")
    ap.add_argument("--seed", type=int, default=1, help="the first seed")
    ap.add_argument("--sensors", nargs="+", default=["2d,3d", "3d", "2d"])
    ap.add_argument("--modes", nargs="+", default=["track", "global"],
                    choices=["track", "global"])
    ap.add_argument("--routes", nargs="+", default=list(bridge_world.ROUTES))
    ap.add_argument("--within", type=float, default=15.0, help="global: converged within, s")
    ap.add_argument("--extra", default="", help="more evaluate arguments, one string")
    args = ap.parse_args()
    if args.seeds < 1:
        ap.error("--seeds must be >= 1")
    for r in args.routes:
        if r not in bridge_world.ROUTES:
            ap.error(f"unknown route {r} (known: {', '.join(bridge_world.ROUTES)})")
    cli = os.environ.get("INCLINE", os.path.join(BUILD, "bindings", "incline"))
    world_dir = os.path.join(args.out, "world")
    os.makedirs(world_dir, exist_ok=True)
    bridge_world.world().write(os.path.join(world_dir, "bridge.obj"))
    for name, points in bridge_world.ROUTES.items():
        with open(os.path.join(world_dir, f"bridge_{name}.csv"), "w") as f:
            f.write("x,y\n" + "".join(f"{x},{y}\n" for x, y in points))
    runs = os.path.join(args.out, "runs")
    os.makedirs(runs, exist_ok=True)
    rows = []
    for mode in args.modes:
        for sensors in args.sensors:
            for route in args.routes:
                for seed in range(args.seed, args.seed + args.seeds):
                    out = os.path.join(runs, f"{mode}_{sensors.replace(',', '+')}_{route}_{seed}.json")
                    run(cli, os.path.join(world_dir, "bridge.obj"),
                        os.path.join(world_dir, f"bridge_{route}.csv"), sensors, seed, mode, out,
                        args.extra.split())
                    with open(out) as f:
                        j = json.load(f)
                    rows.append({"mode": mode, "sensors": sensors, "route": route, "seed": seed,
                                 "mean_3d_m": j["translation_3d"]["mean"],
                                 "max_3d_m": j["translation_3d"]["max"],
                                 "max_2d_m": j["translation_2d"]["max"],
                                 "yaw_mean_rad": j["yaw_mean_rad"],
                                 "converged_s": j.get("global_converged_s"),
                                 "false_confidence": j["false_confidence"],
                                 "estimates": j["replay"]["corrections"],
                                 "realtime_factor": j["realtime_factor"]})
    lines = ["# Two levels: the bridge world", "",
             f"Routes {', '.join(args.routes)}; seeds {args.seed}..{args.seed + args.seeds - 1}. "
             "Tracking: the default 0.3 m / 0.1 rad start, statistics after 5 s; global: told "
             f"nothing, converged = under 0.3 m and 0.1 rad (x, y) for the rest of the run.", "",
             "| mode | sensors | runs | 3D mean m (worst run) | 3D max m | 2D max m | converged "
             f"within {args.within:.0f} s | false confidence |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    summary = {}
    for mode in args.modes:
        for sensors in args.sensors:
            rs = [r for r in rows if r["mode"] == mode and r["sensors"] == sensors]
            total = sum(r["estimates"] for r in rs)
            wrong = sum(r["false_confidence"] * r["estimates"] for r in rs)
            conv = [r for r in rs if r["converged_s"] is not None and r["converged_s"] <= args.within]
            s = {"runs": len(rs),
                 "mean_3d_m": sum(r["mean_3d_m"] for r in rs) / len(rs),
                 "worst_mean_3d_m": max(r["mean_3d_m"] for r in rs),
                 "max_3d_m": max(r["max_3d_m"] for r in rs),
                 "max_2d_m": max(r["max_2d_m"] for r in rs),
                 "converged_within": len(conv) / len(rs) if mode == "global" else None,
                 "false_confidence": wrong / total if total else None}
            summary[f"{mode} {sensors}"] = s
            within = f"{len(conv)}/{len(rs)}" if mode == "global" else "-"
            lines.append(f"| {mode} | {sensors} | {len(rs)} | {s['mean_3d_m']:.3f} "
                         f"({s['worst_mean_3d_m']:.3f}) | {s['max_3d_m']:.3f} | "
                         f"{s['max_2d_m']:.3f} | {within} | {100 * s['false_confidence']:.2f} % |")
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump({"summary": summary, "rows": rows, "args": vars(args)}, f, indent=2)
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
