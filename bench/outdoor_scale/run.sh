#!/usr/bin/env bash
# How every cost grows with the map (issue "large outdoor runs"): for each
# world side, build the map of the generated outdoor world, time the ray
# engine on it, and localize a helios-32 + 2D run on an auto route; then
# tabulate and plot (report.py). Usage:
#   bench/outdoor_scale/run.sh OUT [SIDES] [RESOLUTION] [WORLD_SEED] [ROUTE_M] [RUN_SEED]
# e.g. bench/outdoor_scale/run.sh /tmp/scale "125 250 500 1000" 0.2 1 300 1
# CI runs it on one 60 m world with a 30 m route (tests/cli/CMakeLists.txt).
# PRESET=outdoor (say) localizes with that preset instead of the defaults.
set -euo pipefail
out=${1:?usage: run.sh OUT [SIDES] [RESOLUTION] [WORLD_SEED] [ROUTE_M] [RUN_SEED]}
sides=${2:-125 250 500 1000}
res=${3:-0.2}
wseed=${4:-1}
route_m=${5:-300}
rseed=${6:-1}
here="$(cd "$(dirname "$0")" && pwd)"
incline=${INCLINE:-$here/../../build/bindings/incline}
python=${PYTHON:-/usr/bin/python3}
mkdir -p "$out"
timed() {  # timed LOG CMD...: GNU time's peak memory and wall time into LOG
  /usr/bin/time -f "wall_s %e\npeak_kb %M" -o "$1" "${@:2}"
}
for side in $sides; do
  d="$out/$side"
  mkdir -p "$d"
  world="outdoor:$side:$wseed"
  echo "== $world at $res m" >&2
  # A road crossing is ground with room: the map's flood fill starts there.
  "$incline" world generate --size-m "$side" --seed "$wseed" --out "$d/world.ply" \
    --json "$d/world.json" >&2
  seed_xy=$("$python" - "$d/world.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
xs = [r["at_m"] for r in j["road_lines"] if r["along"] == "y"]
ys = [r["at_m"] for r in j["road_lines"] if r["along"] == "x"]
print(f"{min(xs, key=abs) if xs else 0.0},{min(ys, key=abs) if ys else 0.0}")
PY
)
  rm -f "$d/world.ply"
  timed "$d/build.time" "$incline" map build --input "$world" --resolution "$res" \
    --seed "$seed_xy" --out "$d/map.yaml" >&2
  for t in 1 2; do
    "$incline" raycast bench --map "$d/map.yaml" --sensor helios-32 --max-range 150 \
      --particles 50 --threads "$t" --backends embree --repeats 3 --json "$d/rays_t$t.json" >&2
  done
  timed "$d/evaluate.time" "$incline" evaluate --world "$world" --map "$d/map.yaml" \
    --route "auto:$route_m" --seed "$rseed" --sensors 2d,helios-32 --json "$d/evaluate.json" \
    --preset "${PRESET:-default}" --plots "$d/plots" --quiet >&2
done
"$python" "$here/report.py" "$out" --sides $sides
