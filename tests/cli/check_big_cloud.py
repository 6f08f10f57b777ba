"""A run holding one 80 MB cloud (5 million points in one .bin scan) replays
within bounded memory: it took 4.1 GB resident once, the bar is 2 GB.

  python3 check_big_cloud.py INCLINE WORK_DIR

Simulates a short 3D run on the built-in world, swaps one scan for the big
cloud, replays it under `incline --max-memory 2`, and fails unless the replay
scores the run and its peak resident size stays under 1 GB (getrusage of the
child). Standard library only.
"""

import json
import math
import os
import resource
import shutil
import struct
import subprocess
import sys


def run(cmd):
    print("+", " ".join(cmd), flush=True)
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(done.stdout)
    if done.returncode != 0:
        sys.exit(f"check_big_cloud: exit {done.returncode}: {' '.join(cmd)}")


def big_cloud(path, points):
    """`points` x,y,z,i float32 points: a block of 1,000 on a 6 m ring at
    heights 0-2 m, repeated (fast to write, real readings for the filter)."""
    block = bytearray()
    for k in range(1000):
        a = 2.0 * math.pi * k / 1000.0
        block += struct.pack("<4f", 6.0 * math.cos(a), 6.0 * math.sin(a), 2.0 * (k % 10) / 10.0, 0.0)
    with open(path, "wb") as out:
        out.write(bytes(block) * (points // 1000))


def main():
    incline, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    run_dir, map_yaml = os.path.join(work, "run"), os.path.join(work, "map", "m.yaml")
    run([incline, "simulate", "--out", run_dir, "--sensors", "3d", "--route", "auto:20", "--speed", "2"])
    run([incline, "map", "build", "--input", "builtin", "--out", map_yaml])
    scan = os.path.join(run_dir, "scans", "lidar", "000003.bin")
    if not os.path.exists(scan):
        sys.exit(f"check_big_cloud: {scan} missing: the run layout changed")
    big_cloud(scan, 5_000_000)
    assert os.path.getsize(scan) == 80_000_000
    summary = os.path.join(work, "summary.json")
    run([incline, "--max-memory", "2", "localize", "--map", map_yaml, "--run", run_dir,
         "--quiet", "--json", summary])
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    with open(summary) as f:
        metrics = json.load(f)["metrics"]
    samples, error_m = metrics["samples"], metrics["translation_3d"]["mean"]
    print(f"check_big_cloud: peak resident {peak_mb:.0f} MB, {samples} samples scored, "
          f"mean error {error_m:.3f} m")
    if samples <= 0:
        sys.exit("check_big_cloud: the replay scored nothing")
    if not error_m < 0.3:
        sys.exit(f"check_big_cloud: mean error {error_m} m: the big cloud broke the estimate")
    if peak_mb > 1024.0:
        sys.exit(f"check_big_cloud: peak resident {peak_mb:.0f} MB > 1024 MB")


if __name__ == "__main__":
    main()
