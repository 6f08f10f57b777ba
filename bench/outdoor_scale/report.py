#!/usr/bin/python3
"""Tabulates and plots what bench/outdoor_scale/run.sh measured: one row per
world side, each cost against the map's area on log-log axes, and the slope
of each (how it grows with the area: 1 is linear)."""
import argparse
import csv
import json
import math
import os
import sys


def read_time(path):
    """GNU time's -f "wall_s %e\\npeak_kb %M" output."""
    out = {}
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 2 and parts[0] in ("wall_s", "peak_kb"):
                out[parts[0]] = float(parts[1])
    if "wall_s" not in out or "peak_kb" not in out:
        raise ValueError(f"{path}: no wall_s / peak_kb lines (did the command fail?)")
    return out


def file_mb(folder, suffixes):
    total = 0
    for name in os.listdir(folder):
        if any(name.endswith(s) for s in suffixes):
            total += os.path.getsize(os.path.join(folder, name))
    return total / 1e6


def row_for(out, side):
    d = os.path.join(out, str(side))
    build = read_time(os.path.join(d, "build.time"))
    ev = json.load(open(os.path.join(d, "evaluate.json")))
    evt = read_time(os.path.join(d, "evaluate.time"))
    rays = {t: json.load(open(os.path.join(d, f"rays_t{t}.json")))["backends"]["embree"]
            for t in (1, 2)}
    return {
        "side_m": side,
        "area_km2": (side / 1000.0) ** 2,
        "map_build_s": build["wall_s"],
        "map_build_peak_gb": build["peak_kb"] / 1024 ** 2,
        "octomap_mb": file_mb(d, ("_octo.ot", "_octo.bt")),
        "pgm_mb": file_mb(d, (".pgm",)),
        "map_load_s": ev["map_s"],
        "caster_setup_s": ev["caster"]["setup_s"],
        "caster_memory_mb": ev["caster"]["memory_mb"],
        "caster_primitives": ev["caster"]["primitives"],
        "voxel_bvh_build_s": rays[1]["build_s"],
        "voxel_bvh_memory_mb": rays[1]["memory_mb"],
        "voxel_primitives": rays[1]["primitives"],
        "mrays_1t": rays[1]["rays_per_s"] / 1e6,
        "mrays_2t": rays[2]["rays_per_s"] / 1e6,
        "evaluate_peak_gb": evt["peak_kb"] / 1024 ** 2,
        "ms_per_correction": ev["correct_ms_mean"],
        "realtime_factor": ev["realtime_factor"],
        "route_m": ev["route_length_m"],
        "route_covered_m": ev.get("route_covered_m", 0.0),
        "translation_mean_m": ev["translation_mean_m"],
        "translation_max_m": ev["translation_max_m"],
        "yaw_mean_rad": ev["yaw_mean_rad"],
    }


def slope(xs, ys):
    """Least-squares slope of log y against log x."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len(pts) < 2:
        return float("nan")
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx > 0 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("out")
    ap.add_argument("--sides", nargs="+", type=float, required=True)
    a = ap.parse_args()
    sides = [int(s) if float(s).is_integer() else s for s in a.sides]
    rows = [row_for(a.out, s) for s in sides]
    keys = list(rows[0].keys())
    with open(os.path.join(a.out, "table.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    areas = [r["area_km2"] for r in rows]
    slopes = {k: slope(areas, [r[k] for r in rows]) for k in keys if k not in ("side_m", "area_km2")}
    json.dump({"rows": rows, "loglog_slope_vs_area": slopes},
              open(os.path.join(a.out, "summary.json"), "w"), indent=2)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write("| " + " | ".join(keys) + " |\n| " + " | ".join("---" for _ in keys) + " |\n")
        for r in rows:
            f.write("| " + " | ".join(f"{r[k]:.4g}" if isinstance(r[k], float) else str(r[k])
                                      for k in keys) + " |\n")
        f.write("| slope vs area | | " + " | ".join(f"{slopes[k]:.2f}" for k in keys[2:]) + " |\n")
    print(open(os.path.join(a.out, "table.md")).read())
    try:
        import matplotlib
    except ImportError:
        print("matplotlib is not installed (apt-get install python3-matplotlib): no scaling.png",
              file=sys.stderr)
        return 0
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plotted = ["map_build_s", "map_build_peak_gb", "octomap_mb", "map_load_s", "caster_setup_s",
               "caster_memory_mb", "caster_primitives", "evaluate_peak_gb", "mrays_1t",
               "mrays_2t", "ms_per_correction", "realtime_factor", "translation_mean_m",
               "translation_max_m"]
    cols = 4
    rws = math.ceil(len(plotted) / cols)
    fig, axes = plt.subplots(rws, cols, figsize=(4 * cols, 3.2 * rws))
    for ax, k in zip(axes.flat, plotted):
        ax.loglog(areas, [r[k] for r in rows], "o-")
        ax.set_title(f"{k} (slope {slopes[k]:.2f})", fontsize=9)
        ax.set_xlabel("map area, km²", fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[len(plotted):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "scaling.png"), dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
