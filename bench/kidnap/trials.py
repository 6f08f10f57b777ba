#!/usr/bin/python3
"""Kidnap trials (the paper's third experiment, issue "lost and found"): the
simulated robot is carried 1-2 m (or anywhere, --anywhere) at a random time
in a random direction and turned a little, while its odometry sees nothing;
`incline evaluate --kidnap` measures how soon the quality and the covariance
trace noticed and how soon the filter was back under 0.2 m for 2 s.

Each trial draws, from its own seed: a route of --routes (in turn), the
time (after --min-before s, at least --min-after s before the end), the
move and the turn. A landing must be free ground with room for the robot
(every point within 0.45 m traversable on the world's map) within 0.5 m of
the height it left; else the trial draws again. Writes OUT/trial_NN.json
(and plots for the first --plots trials), OUT/summary.json and
OUT/summary.md:

    bench/kidnap/trials.py OUT --world WORLD --routes A.csv B.csv ... \\
        --trials 20 --seed 100

INCLINE (the CLI) and PYTHONPATH (the module, build/python) default to the
build folder next to this script.
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
BUILD = os.path.join(HERE, "..", "..", "build")
sys.path.insert(0, os.environ.get("INCLINE_PYTHON", os.path.join(BUILD, "python")))
import numpy as np  # noqa: E402

import incline  # noqa: E402

CLEARANCE_M = 0.45


def clear(grid, x, y):
    """Every point within CLEARANCE_M of (x, y) is traversable ground."""
    pts = [(x, y)]
    for r in (0.2, CLEARANCE_M):
        for k in range(12):
            a = 2 * math.pi * k / 12
            pts.append((x + r * math.cos(a), y + r * math.sin(a)))
    _, status = grid.ground_at(np.array(pts))
    return bool(np.all(np.asarray(status) == 0))


def draw(rng, truth, duration, grid, args):
    """A kidnap (t, dx, dy, dyaw) whose landing is clear, or None."""
    traversable = None
    for _ in range(200):
        t = round(rng.uniform(args.min_before, duration - args.min_after), 2)
        i = int(np.searchsorted(truth[:, 0], t))
        x, y, z = truth[min(i, len(truth) - 1), 1:4]
        if args.anywhere:
            if traversable is None:
                info = grid.info()
                res = info["resolution_m"]
                ox, oy, _ = info["origin"]
                rows, cols = np.nonzero(grid.traversable)
                traversable = (ox + (cols + 0.5) * res, oy + (rows + 0.5) * res)
            k = rng.randrange(len(traversable[0]))
            tx, ty = float(traversable[0][k]), float(traversable[1][k])
            dyaw = rng.uniform(-math.pi, math.pi)
        else:
            d = rng.uniform(args.min_m, args.max_m)
            a = rng.uniform(-math.pi, math.pi)
            tx, ty = x + d * math.cos(a), y + d * math.sin(a)
            dyaw = rng.uniform(-args.max_dyaw, args.max_dyaw)
        height = grid.height_at((tx, ty))
        if not math.isfinite(height) or abs(height - z) > 0.5 or not clear(grid, tx, ty):
            continue
        return t, tx - x, ty - y, dyaw
    return None


def summarize(rows, args):
    n = len(rows)
    q = [r for r in rows if r["detect_quality_s"] is not None and r["detect_quality_s"] <= 1.0]
    earlier = [r for r in rows if r["detect_quality_s"] is not None and (
        r["detect_trace_s"] is None or r["detect_quality_s"] < r["detect_trace_s"])]
    rec = [r for r in rows if r["recovery_s"] is not None and r["recovery_s"] <= args.recover_within]
    samples = sum(r["samples"] for r in rows)
    wrong = sum(r["false_confidence"] * r["samples"] for r in rows)
    fitted = sum(r["false_good_quality"] * r["samples"] for r in rows)
    return {
        "trials": n,
        "quality_within_1s": len(q) / n,
        "quality_before_trace": len(earlier) / n,
        "recovered_within_s": args.recover_within,
        "recovered": len(rec) / n,
        "recovery_s_median": float(np.median([r["recovery_s"] for r in rows
                                              if r["recovery_s"] is not None] or [math.nan])),
        "false_confidence": wrong / samples if samples else None,
        "false_good_quality": fitted / samples if samples else None,
        "estimates": samples,
        "recover_ms_mean": float(np.mean([r["recover_ms_mean"] for r in rows])),
    }


def markdown(rows, s, args):
    def sec(v):
        return "never" if v is None else f"{v:.2f}"
    lines = [
        f"# Kidnap trials: {args.world}",
        "",
        f"{s['trials']} trials, sensors {args.sensors}, "
        + ("kidnapped anywhere on the map" if args.anywhere else
           f"carried {args.min_m}-{args.max_m} m, turned up to {args.max_dyaw} rad")
        + f", seeds {args.seed}..{args.seed + args.trials - 1}.",
        "",
        f"- quality noticed within 1 s: {100 * s['quality_within_1s']:.0f} %",
        f"- quality before the covariance trace (3x its median): "
        f"{100 * s['quality_before_trace']:.0f} %",
        f"- recovered (under 0.2 m for 2 s) within {args.recover_within:.0f} s: "
        f"{100 * s['recovered']:.0f} % (median {s['recovery_s_median']:.2f} s)",
        f"- false confidence (claimed confident while > 0.5 m off): "
        f"{100 * s['false_confidence']:.2f} % of {s['estimates']} estimates "
        f"(Eq. 9 quality above good while > 0.5 m off: {100 * s['false_good_quality']:.2f} %)",
        f"- a search (recovery or not): {s['recover_ms_mean']:.0f} ms mean",
        "",
        "| trial | route | seed | t s | move m | turn rad | quality s | trace s | recovered s "
        "| recoveries / searches | error mean m |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {r['trial']} | {r['route']} | {r['seed']} | {r['t']:.2f} | {r['move_m']:.2f} "
            f"| {r['dyaw']:.2f} | {sec(r['detect_quality_s'])} | {sec(r['detect_trace_s'])} "
            f"| {sec(r['recovery_s'])} | {r['recoveries']} / {r['searches']} "
            f"| {r['translation_mean_m']:.3f} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--world", required=True)
    ap.add_argument("--routes", nargs="+", required=True)
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--seed", type=int, default=100)
    ap.add_argument("--sensors", default="2d,3d")
    ap.add_argument("--min-m", type=float, default=1.0)
    ap.add_argument("--max-m", type=float, default=2.0)
    ap.add_argument("--max-dyaw", type=float, default=0.3)
    ap.add_argument("--anywhere", action="store_true", help="land anywhere on the map's ground")
    ap.add_argument("--min-before", type=float, default=15.0)
    ap.add_argument("--min-after", type=float, default=15.0)
    ap.add_argument("--recover-within", type=float, default=10.0)
    ap.add_argument("--plots", type=int, default=3, help="trials that also write plots")
    ap.add_argument("--extra", default="", help="more evaluate arguments, one string")
    args = ap.parse_args()
    if args.trials < 1:
        ap.error("--trials must be >= 1")
    cli = os.environ.get("INCLINE", os.path.join(BUILD, "bindings", "incline"))
    os.makedirs(args.out, exist_ok=True)
    routes = {}
    rows = []
    for i in range(args.trials):
        route = args.routes[i % len(args.routes)]
        if route not in routes:
            run = incline.simulate(world=args.world, route=route, sensors="2d")
            truth = np.asarray(run.ground_truth)
            grid = incline.Map.build(args.world, 0.1, seed=tuple(truth[0, 1:3]))
            routes[route] = (truth, run.duration, grid)
        truth, duration, grid = routes[route]
        seed = args.seed + i
        rng = random.Random(seed)
        kidnap = draw(rng, truth, duration, grid, args)
        if kidnap is None:
            sys.exit(f"trial {i}: no clear landing found on {route}")
        t, dx, dy, dyaw = kidnap
        spec = f"{t}:{dx:.4f},{dy:.4f},{dyaw:.4f}"
        out = os.path.join(args.out, f"trial_{i:02d}.json")
        cmd = [cli, "evaluate", "--world", args.world, "--route", route, "--sensors",
               args.sensors, "--seed", str(seed), "--kidnap", spec,
               "--json", out, "--quiet"] + args.extra.split()
        if i < args.plots:
            cmd += ["--plots", os.path.join(args.out, f"trial_{i:02d}")]
        print(f"trial {i + 1}/{args.trials}: {os.path.basename(route)} seed {seed}, "
              f"t {t:.2f} s, move {math.hypot(dx, dy):.2f} m, turn {dyaw:.2f} rad",
              file=sys.stderr, flush=True)
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        with open(out) as f:
            j = json.load(f)
        k = j["kidnaps"][0]
        rows.append({"trial": i, "route": os.path.basename(route), "seed": seed, "kidnap": spec,
                     "t": t,
                     "move_m": math.hypot(dx, dy), "dyaw": dyaw,
                     "detect_quality_s": k["detect_quality_s"],
                     "detect_trace_s": k["detect_trace_s"], "recovery_s": k["recovery_s"],
                     "recoveries": j["replay"]["recoveries"],
                     "searches": j["replay"]["recovery_searches"],
                     "recover_ms_mean": j["replay"]["recover_ms_mean"],
                     "false_confidence": j["false_confidence"],
                     "false_good_quality": j["false_good_quality"],
                     "samples": j["replay"]["corrections"],
                     "translation_mean_m": j["translation_mean_m"]})
    s = summarize(rows, args)
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump({"summary": s, "trials": rows, "args": vars(args)}, f, indent=2)
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write(markdown(rows, s, args))
    print(markdown(rows, s, args))


if __name__ == "__main__":
    main()
