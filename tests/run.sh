#!/usr/bin/env bash
# Configures, builds and runs every test. The README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${INCLINE_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DINCLINE_WARNINGS_AS_ERRORS=ON
cmake --build "$build" --parallel "$(nproc)"
ctest --test-dir "$build" --output-on-failure --parallel "$(nproc)"
