#!/usr/bin/env python3
"""Summarises the paper experiment's runs as Markdown tables.

Usage: python3 bench/paper_table.py OUT           (OUT as given to paper_experiment.sh)
       python3 bench/paper_table.py --sweep DIR   (DIR of python3 -m incline.sweep
                                                   bench/sweeps/paper.yaml --out DIR)
Standard library only.
"""
import csv
import glob
import json
import os
import sys

PAPER = {  # the paper's simulation rows (DESIGN.md): mean, yaw mean, max, yaw max
    "2d": (0.123, 0.060, 0.404, 0.070),
    "3d": (0.116, 0.008, 0.433, 0.073),
    "2d+3d": (0.106, 0.006, 0.314, 0.084),
}


def load(out):
    runs = {}
    for path in sorted(glob.glob(os.path.join(out, "*.json"))):
        name = os.path.basename(path)[:-5]
        parts = name.rsplit("_", 2)
        if len(parts) != 3:
            continue
        route, sensors, variant = parts
        with open(path, encoding="utf-8") as f:
            runs[(route, sensors, variant)] = json.load(f)
    return runs


def _number(text):
    try:
        return float(text)
    except ValueError:
        return text


def load_sweep(out):
    """The same from a sweep's results.csv: route (the CSV's name), sensors
    ("2d,3d" as "2d+3d"), variant (the spec's label); nested JSON keys
    (translation_2d.mean) become nested again."""
    runs = {}
    with open(os.path.join(out, "results.csv"), newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            if row["status"] != "ok":
                print(f"paper_table: run {row['id']} failed: {row['status']}", file=sys.stderr)
                continue
            j = {}
            for key, value in row.items():
                if value == "":
                    continue
                node = j
                *parents, leaf = key.split(".")
                for p in parents:
                    node = node.setdefault(p, {})
                node[leaf] = _number(value)
            route = os.path.splitext(os.path.basename(row["route"]))[0]
            runs[(route, row["sensors"].replace(",", "+"), row["label"])] = j
    return runs


def mean(values):
    return sum(values) / len(values) if values else float("nan")


def main():
    args = sys.argv[1:]
    if args[:1] == ["--sweep"]:
        if len(args) != 2:
            sys.exit("usage: paper_table.py --sweep DIR")
        runs = load_sweep(args[1])
    else:
        runs = load(args[0] if args else "out/paper")
    routes = sorted({r for r, _, _ in runs})
    print("| route | sensors | backend | mean (3D) m | max m | 2D mean m | yaw mean rad | yaw max rad"
          " | ms/correction | real-time factor |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for route in routes:
        for sensors in ("2d", "3d", "2d+3d"):
            for variant in ("embree", "terrain", "octomap", "planar"):
                j = runs.get((route, sensors, variant))
                if j is None:
                    continue
                print(f"| {route} | {sensors} | {variant} | {j['translation_mean_m']:.3f} | "
                      f"{j['translation_max_m']:.3f} | {j['translation_2d']['mean']:.3f} | "
                      f"{j['yaw_mean_rad']:.4f} | {j['yaw_max_rad']:.4f} | "
                      f"{j['correct_ms_mean']:.1f} | {j['realtime_factor']:.2f} |")
    print()
    print("| sensors | backend | runs | mean of means m | max of maxes m | mean yaw rad | max yaw rad"
          " | paper mean / max / yaw mean / yaw max |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for sensors in ("2d", "3d", "2d+3d"):
        for variant in ("embree", "terrain", "octomap", "planar"):
            js = [runs[(r, sensors, variant)] for r in routes if (r, sensors, variant) in runs]
            if not js:
                continue
            key = "translation_2d" if variant == "planar" else None
            means = [j[key]["mean"] if key else j["translation_mean_m"] for j in js]
            maxes = [j[key]["max"] if key else j["translation_max_m"] for j in js]
            p = PAPER[sensors]
            print(f"| {sensors} | {variant}{' (2D error)' if key else ''} | {len(js)} | "
                  f"{mean(means):.3f} | {max(maxes):.3f} | "
                  f"{mean([j['yaw_mean_rad'] for j in js]):.4f} | "
                  f"{max(j['yaw_max_rad'] for j in js):.4f} | "
                  f"{p[0]} / {p[2]} / {p[1]} / {p[3]} |")
    pairs = [(runs[(r, "2d", "embree")], runs[(r, "2d", "octomap")]) for r in routes
             if (r, "2d", "embree") in runs and (r, "2d", "octomap") in runs]
    if pairs:
        print()
        print("| route (2D) | Embree mean m | OctoMap mean m | difference | Embree ms | OctoMap ms |"
              " speed-up per correction | replay speed-up |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        for (e, o), route in zip(pairs, [r for r in routes if (r, "2d", "octomap") in runs]):
            diff = (o["translation_mean_m"] - e["translation_mean_m"]) / e["translation_mean_m"]
            print(f"| {route} | {e['translation_mean_m']:.3f} | {o['translation_mean_m']:.3f} | "
                  f"{100 * diff:+.1f} % | {e['correct_ms_mean']:.2f} | {o['correct_ms_mean']:.1f} | "
                  f"{o['correct_ms_mean'] / e['correct_ms_mean']:.1f}x | "
                  f"{e['realtime_factor'] / o['realtime_factor']:.1f}x |")


if __name__ == "__main__":
    main()
