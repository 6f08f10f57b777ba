#!/usr/bin/env bash
# The main job: build incline, then `incline demo` — simulate the built-in
# world with a 2D and a 3D lidar, build its map, localize with Embree (the
# terrain caster) from a 0.3 m / 0.1 rad offset, score against the ground
# truth, and write the plots (out/demo/).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${INCLINE_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" --parallel "$(nproc)" --target incline
"$build/bindings/incline" demo "$@"
