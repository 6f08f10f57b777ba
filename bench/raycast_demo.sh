#!/usr/bin/env bash
# The main job until the localization demo lands: build incline, then verify
# the Embree backend against OctoMap's castRay and benchmark both, on the
# built-in map (made in code, no files needed). Reports go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${INCLINE_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" --parallel "$(nproc)" --target incline
mkdir -p out
"$build/bindings/incline" raycast verify --map builtin --sensor vlp16 --particles 100 \
  --max-range 30 --json out/raycast_verify.json
"$build/bindings/incline" raycast bench --map builtin --sensor vlp16 --particles 50 \
  --max-range 10 --threads 1 --json out/raycast_bench.json
echo "reports: out/raycast_verify.json out/raycast_bench.json"
