#!/usr/bin/env bash
# Sweep throughput and overhead on this machine. Runs bench/sweeps/throughput.yaml
# (ten 2D runs on the paper world) with one single-threaded worker and then
# with two, on one prebuilt map, and checks that both give the same numbers;
# then bench/sweeps/overhead.yaml (twenty 10 m runs) with one and two workers.
# The machine's own ceiling comes last: the same throughput runs as bare
# incline processes without Dask, one at a time and two at a time (two
# processes side by side on this 2-core VM are not always 2x: they share
# caches and memory). Writes OUT/scaling.json and prints it. Run it alone on
# the machine.
# Usage: bench/sweeps/scaling.sh [OUT]   (default out/sweep-scaling)
# Environment: INCLINE_BUILD_DIR (default build), INCLINE_CLI, PYTHONPATH
# (default: the build's python folder).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${INCLINE_BUILD_DIR:-build}
out=${1:-out/sweep-scaling}
export INCLINE_CLI=${INCLINE_CLI:-$build/bindings/incline}
export PYTHONPATH=${PYTHONPATH:-$build/python}
py=/usr/bin/python3
mkdir -p "$out"
for spec in throughput overhead; do
  # The map first, so that both timings are of the runs alone.
  $py - "$spec" "$out/maps" <<'PY'
import sys
from incline import sweep
from incline.sweep import tasks
spec = sweep.load(f"bench/sweeps/{sys.argv[1]}.yaml")
for job in spec.maps.values():
    print("map:", tasks.ensure_map(job, sys.argv[2]), file=sys.stderr)
PY
  for w in 1 2; do
    rm -rf "$out/$spec-w$w"
    $py -m incline.sweep "bench/sweeps/$spec.yaml" --out "$out/$spec-w$w" --workers "$w" \
      --map-cache "$out/maps"
  done
done
$py - "$out" <<'PY'
# Bare processes: the sweep's commands, run by a thread pool of 1 and of 2.
import concurrent.futures, json, os, subprocess, sys, tempfile, time
from incline import sweep
from incline.sweep import tasks
out = sys.argv[1]
spec = sweep.load("bench/sweeps/throughput.yaml")
cli = tasks.find_cli()
scratch = tempfile.mkdtemp()
cmds = [tasks.evaluate_command(cli, r, tasks.ensure_map(spec.maps[r["map"]], f"{out}/maps"),
                               spec.run_settings, f"{scratch}/{r['id']}.json") for r in spec.runs]
bare = {}
for n in (1, 2):
    t0 = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(n) as pool:
        codes = list(pool.map(lambda c: subprocess.run(c, stderr=subprocess.DEVNULL).returncode,
                              cmds))
    bare[n] = time.monotonic() - t0
    assert codes == [0] * len(cmds), codes
    print(f"bare processes, {n} at a time: {bare[n]:.1f} s", file=sys.stderr)
json.dump(bare, open(os.path.join(out, "bare.json"), "w"))
PY
$py - "$out" <<'PY'
import json, os, sys
import pandas as pd
out = sys.argv[1]
accuracy = ["translation_mean_m", "translation_max_m", "yaw_mean_rad", "yaw_max_rad",
            "quality_mean"]
report = {}
for spec in ("throughput", "overhead"):
    s = {w: json.load(open(os.path.join(out, f"{spec}-w{w}", "session.json"))) for w in (1, 2)}
    t = {w: pd.read_csv(os.path.join(out, f"{spec}-w{w}", "results.csv")).set_index("id")
         for w in (1, 2)}
    same = all(t[1].loc[i, k] == t[2].loc[i, k] for i in t[1].index for k in accuracy)
    report[spec] = {
        "runs": len(t[1]),
        "ok": int((t[1]["status"] == "ok").sum() + (t[2]["status"] == "ok").sum()),
        "one_worker_s": s[1]["elapsed_s"], "two_workers_s": s[2]["elapsed_s"],
        "speedup": s[1]["elapsed_s"] / s[2]["elapsed_s"],
        "run_wall_s_one": s[1]["run_wall_s"], "run_wall_s_two": s[2]["run_wall_s"],
        "overhead_s_per_run_one": s[1].get("overhead_s_per_run"),
        "overhead_s_per_run_two": s[2].get("overhead_s_per_run"),
        "same_numbers": bool(same)}
bare = json.load(open(os.path.join(out, "bare.json")))
report["bare_processes"] = {"one_at_a_time_s": bare["1"], "two_at_a_time_s": bare["2"],
                            "speedup": bare["1"] / bare["2"]}
report["throughput"]["speedup_over_bare_speedup"] = (report["throughput"]["speedup"]
                                                     / report["bare_processes"]["speedup"])
with open(os.path.join(out, "scaling.json"), "w") as f:
    json.dump(report, f, indent=1)
print(json.dumps(report, indent=1))
PY
