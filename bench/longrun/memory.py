"""Does a long replay keep its memory flat? Simulates a run of MINUTES of data
on a world, replays it with `incline localize`, and samples the replay's
resident size (VmRSS) twice a second; writes memory.csv, memory.png and
memory.json (peak, the size at 10 % / 50 % / 100 % of the replay, the growth
after the first 10 % and over the second half, the numbers that say "flat":
the replay keeps one record per correction, a few MB per hour of data).

  /usr/bin/python3 bench/longrun/memory.py OUT [--minutes 30] [--sensors 2d,3d]
      [--world builtin] [--speed 1] [--seed 1] [--keep-run]

INCLINE names the CLI (default build/bindings/incline). The run folder is
deleted afterwards unless --keep-run (30 minutes of a VLP-16 are ~8 GB).
"""

import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def rss_mb(pid):
    """The resident size of process `pid` in MB, or None once it is gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def at_fraction(samples, fraction):
    """The RSS of the first sample at or after `fraction` of the wall time."""
    end = samples[-1][0]
    for t, mb in samples:
        if t >= fraction * end:
            return mb
    return samples[-1][1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--sensors", default="2d,3d")
    ap.add_argument("--world", default="builtin")
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--keep-run", action="store_true")
    a = ap.parse_args()
    if not a.minutes > 0:
        sys.exit("memory.py: --minutes must be > 0")
    incline = os.environ.get("INCLINE", os.path.join(HERE, "..", "..", "build", "bindings", "incline"))
    os.makedirs(a.out, exist_ok=True)
    run_dir = os.path.join(a.out, "run")
    map_yaml = os.path.join(a.out, "map", "map.yaml")
    shutil.rmtree(run_dir, ignore_errors=True)
    route_m = max(5.0, a.minutes * 60.0 * a.speed)
    print(f"memory.py: simulating {a.minutes:g} min ({route_m:.0f} m) of {a.sensors} on {a.world}",
          flush=True)
    subprocess.run([incline, "simulate", "--world", a.world, "--route", f"auto:{route_m:.0f}",
                    "--sensors", a.sensors, "--speed", str(a.speed), "--seed", str(a.seed),
                    "--out", run_dir], check=True, stdout=subprocess.DEVNULL)
    subprocess.run([incline, "map", "build", "--input", a.world, "--out", map_yaml], check=True,
                   stdout=subprocess.DEVNULL)
    summary = os.path.join(a.out, "summary.json")
    cmd = [incline, "localize", "--map", map_yaml, "--run", run_dir, "--quiet", "--json", summary]
    print("memory.py: " + " ".join(cmd), flush=True)
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
    samples = []
    while proc.poll() is None:
        mb = rss_mb(proc.pid)
        if mb is not None:
            samples.append((time.monotonic() - t0, mb))
        time.sleep(0.5)
    wall_s = time.monotonic() - t0
    if proc.returncode != 0:
        sys.exit(f"memory.py: the replay failed (exit {proc.returncode})")
    if len(samples) < 4:
        sys.exit(f"memory.py: {len(samples)} samples of the replay's memory: too short to judge")
    with open(summary) as f:
        metrics = json.load(f)["metrics"]
    with open(os.path.join(a.out, "memory.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["wall_s", "rss_mb"])
        w.writerows((f"{t:.2f}", f"{mb:.1f}") for t, mb in samples)
    at10, at50, at100 = (at_fraction(samples, x) for x in (0.1, 0.5, 1.0))
    after10 = [mb for t, mb in samples if t >= 0.1 * samples[-1][0]]
    result = {
        "minutes_of_data": a.minutes,
        "sensors": a.sensors,
        "world": a.world,
        "replay_wall_s": round(wall_s, 1),
        "realtime_factor": metrics["realtime_factor"],
        "samples": len(samples),
        "peak_rss_mb": round(max(mb for _, mb in samples), 1),
        "rss_mb_at_10pct": round(at10, 1),
        "rss_mb_at_50pct": round(at50, 1),
        "rss_mb_at_end": round(at100, 1),
        "growth_after_10pct_mb": round(max(after10) - at10, 1),
        "growth_second_half_mb": round(max(mb for t, mb in samples if t >= 0.5 * samples[-1][0]) - at50, 1),
        "translation_mean_m": metrics["translation_3d"]["mean"],
    }
    with open(os.path.join(a.out, "memory.json"), "w") as f:
        json.dump(result, f, indent=2)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 3.2))
        ax.plot([t / 60.0 for t, _ in samples], [mb for _, mb in samples], lw=1.2)
        ax.set_xlabel("replay wall time (min)")
        ax.set_ylabel("resident memory (MB)")
        ax.set_ylim(0, max(mb for _, mb in samples) * 1.2)
        ax.set_title(f"incline localize, {a.minutes:g} min of {a.sensors} data on {a.world}")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, "memory.png"), dpi=120)
    except ImportError:
        print("memory.py: no matplotlib: memory.png not drawn", file=sys.stderr)
    if not a.keep_run:
        shutil.rmtree(run_dir, ignore_errors=True)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
