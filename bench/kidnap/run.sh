#!/usr/bin/env bash
# Reruns the kidnap report (bench/reports/2026-12-18-kidnap): 1-2 m kidnaps
# on the paper world's five routes, global localization from random starts on
# the built-in and the paper worlds (2D + 3D, 3D alone, 2D alone), and
# kidnaps to anywhere on both worlds. Usage: bench/kidnap/run.sh OUT [NEAR_TRIALS] [GLOBAL_TRIALS] [ANYWHERE_TRIALS]
# Needs the build (INCLINE, PYTHONPATH default to build/) and ../shared/data.
set -euo pipefail
out=${1:?usage: run.sh OUT [NEAR_TRIALS] [GLOBAL_TRIALS] [ANYWHERE_TRIALS]}
near=${2:-20}
glob=${3:-10}
anywhere=${4:-10}
here="$(cd "$(dirname "$0")" && pwd)"
world="$here/../../../shared/data/worlds/simple_uneven_house.dae"
[[ -f $world ]] || { echo "run.sh: $world not found (../shared/data)" >&2; exit 2; }
routes="$here/../routes"
python=${PYTHON:-/usr/bin/python3}
"$python" "$here/trials.py" "$out/near" --world "$world" --trials "$near" --seed 600 --plots 3 \
  --routes "$routes"/house_{1_west_to_east,2_rooms,3_south_loop,4_north,5_west_hill}.csv
"$python" "$here/global_trials.py" "$out/global_builtin" --world builtin --trials "$glob" \
  --seed 300 --sensors 2d,3d 3d 2d
"$python" "$here/global_trials.py" "$out/global_paper" --world "$world" --trials "$glob" \
  --seed 400 --sensors 2d,3d 3d 2d
"$python" "$here/trials.py" "$out/anywhere" --world "$world" --anywhere --trials "$anywhere" \
  --seed 500 --recover-within 30 --plots 2 \
  --routes "$routes"/confirm/house_{1_west_to_east,2_rooms,3_south_loop,4_north,5_west_hill}_reversed.csv
# The built-in route is 112 s: a kidnap leaves at least 32 s to recover in.
"$python" "$here/trials.py" "$out/anywhere_builtin" --world builtin --routes builtin --anywhere \
  --trials "$anywhere" --seed 700 --recover-within 30 --min-after 32 --plots 2
