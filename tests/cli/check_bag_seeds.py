"""Localizes a bag once per seed and counts the runs that followed the
robot (check_bag_trajectory.py's test): on a bag whose scans say little
(the Neato's, 2-40 returns of 361) one seed's outcome is chance, so the
claim is a fraction of the seeds.

usage: check_bag_seeds.py CLI BAG MAP CONFIG ODOMETRY_CSV OUT_DIR SEEDS NEEDED
"""
import os
import subprocess
import sys

from check_bag_trajectory import check

cli, bag, map_yaml, config, odometry, out, seeds, needed = sys.argv[1:9]
os.makedirs(out, exist_ok=True)
with open(config, encoding="utf-8") as f:
    base = f.read()
followed = []
for seed in range(1, int(seeds) + 1):
    run_dir = os.path.join(out, f"seed{seed}")
    seeded = os.path.join(out, f"seed{seed}.yaml")
    with open(seeded, "w", encoding="utf-8") as f:
        f.write(base + f"\nseed: {seed}\n")
    run = subprocess.run([cli, "localize", "--bag", bag, "--map", map_yaml, "--config", seeded,
                          "--out", run_dir, "--quiet"], capture_output=True, text=True, check=False)
    if run.returncode != 0:
        sys.exit(f"seed {seed}: {cli} localize failed ({run.returncode}): {run.stderr.strip()}")
    summary, problems = check(os.path.join(run_dir, "trajectory.tum"), odometry, 100, 0.5, 0.5)
    print(f"seed {seed}: {'; '.join(problems) if problems else summary}")
    if not problems:
        followed.append(seed)
print(f"{len(followed)} of {seeds} seeds followed the odometry (needed {needed})")
if len(followed) < int(needed):
    sys.exit(1)
