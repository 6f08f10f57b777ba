#!/usr/bin/env bash
# The paper's simulation experiment on its own world: the map built from
# simple_uneven_house.dae, five routes (bench/routes/house_*.csv) up and down
# the house's ramps, through its rooms and over the hills, with the 2D lidar,
# the 3D lidar and both, from a 0.3 m / 0.1 rad offset; the 2D runs also with
# the OctoMap backend and with the planar baseline. Results in OUT (default
# out/paper): one JSON and a plot folder per run; summarise with
# bench/paper_table.py OUT. Environment: RES (map resolution, default 0.1),
# SETS=lidar to run only the 3D and 2D + 3D Embree runs, SETS=terrain to run
# the 2D, 3D and 2D + 3D runs with the terrain caster (Embree, ground from the
# elevation grid, faces at their voxels' mid-plane) only; CONFIG=FILE passes a
# localizer YAML to every run but the planar ones (default: the built-in
# defaults); IMU_NOISE=RAD sets the simulated IMU's roll/pitch std (default
# 0.01); SENSORS="2d,3d" limits the terrain set to those sensor sets (default
# "2d 3d 2d,3d"); SEED=S (default 1); ROUTES="GLOB..." replaces the five
# routes (e.g. bench/routes/confirm/*.csv, the same routes driven backwards,
# never tuned on). The same grid as a sweep (Dask, resumable):
# bench/sweeps/paper.yaml, tabulated by bench/paper_table.py --sweep DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${INCLINE_BUILD_DIR:-build}
out=${1:-out/paper}
world=${INCLINE_SHARED_DATA:-../shared/data}/worlds/simple_uneven_house.dae
if [[ ! -f "$world" ]]; then
  echo "paper_experiment: $world is absent (../shared/data); nothing to do" >&2
  exit 0
fi
cmake --build "$build" --parallel "$(nproc)" --target incline
incline="$build/bindings/incline"
mkdir -p "$out"
res=${RES:-0.1}
sets=${SETS:-all}
[[ -f "$out/map/house.yaml" ]] ||
  "$incline" map build --input "$world" --resolution "$res" --seed 0,0 --out "$out/map/house.yaml"
cat > "$out/planar.yaml" <<'YAML'
init_error_x: 0.3
init_error_y: 0.3
init_error_yaw: 0.1
planar: true
correction_sources:
  laser: {type: laser}
YAML
config=()
[[ -n ${CONFIG:-} ]] && config=(--config "$CONFIG")
sim=(--seed "${SEED:-1}")
[[ -n ${IMU_NOISE:-} ]] && sim+=(--imu-noise "$IMU_NOISE")
run() {  # name, then evaluate's arguments
  local name=$1
  shift
  [[ -f "$out/$name.json" ]] && return 0
  echo "== $name" >&2
  local extra=("${config[@]}")
  [[ " $* " == *" --config "* ]] && extra=()  # the planar runs bring their own
  "$incline" evaluate --world "$world" --map "$out/map/house.yaml" "${sim[@]}" --quiet \
    --json "$out/$name.json" --plots "$out/$name" "${extra[@]}" "$@"
}
if [[ $sets == terrain ]]; then
  for route in ${ROUTES:-bench/routes/house_*.csv}; do
    r=$(basename "$route" .csv)
    for s in ${SENSORS:-2d 3d 2d,3d}; do
      run "${r}_${s/,/+}_terrain" --route "$route" --sensors "$s" --backend terrain
    done
  done
  exit 0
fi
for route in ${ROUTES:-bench/routes/house_*.csv}; do
  r=$(basename "$route" .csv)
  for s in 2d 3d 2d,3d; do
    [[ $sets == lidar && $s == 2d ]] && continue
    run "${r}_${s/,/+}_embree" --route "$route" --sensors "$s" --backend embree
  done
  [[ $sets == lidar ]] && continue
  run "${r}_2d_planar" --route "$route" --sensors 2d --backend embree --config "$out/planar.yaml"
done
[[ $sets == lidar ]] && exit 0
for route in ${ROUTES:-bench/routes/house_*.csv}; do
  r=$(basename "$route" .csv)
  run "${r}_2d_octomap" --route "$route" --sensors 2d --backend octomap
done
