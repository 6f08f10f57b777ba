#!/usr/bin/env bash
# The sanitizer smoke (CI runs it after tests/run.sh): the filter's and the
# localizer's tests and the file readers' fuzz drivers (seeds from the
# shared data and their mutants) built with GCC's AddressSanitizer and
# UndefinedBehaviorSanitizer (leaks included); any report fails it.
#   bash tests/sanitize.sh [BUILD_DIR=build-sanitize] [SANITIZERS=address,undefined]
# ThreadSanitizer is tests/tsan.sh (not run by CI: it needs a oneTBB built
# with TSan, and about 15 minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-sanitize}
sanitizers=${2:-address,undefined}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DINCLINE_WARNINGS_AS_ERRORS=ON \
  -DINCLINE_SANITIZE="$sanitizers" -DINCLINE_BUILD_PYTHON=OFF -DINCLINE_BUILD_BENCHMARKS=OFF
targets=(test_core test_localizer fuzz_cdr fuzz_bag_file fuzz_map_file fuzz_cloud_file fuzz_mesh_file fuzz_run_folder fuzz_config_file)
cmake --build "$build" --parallel "$(nproc)" --target "${targets[@]}"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/lsan.supp:print_suppressions=0}
"$build/tests/test_core" --gtest_brief=1
"$build/tests/test_localizer" --gtest_brief=1
# Seeded in code: a simulated run folder, the presets and a map's YAML.
"$build/tests/fuzz/fuzz_run_folder" --seeds-from . --mutations 10 > /dev/null
"$build/tests/fuzz/fuzz_config_file" --seeds-from . --mutations 100 > /dev/null
data=../shared/data
if [[ -d $data/bags ]]; then
  "$build/tests/fuzz/fuzz_cdr" --seeds-from "$data/bags" --mutations 100 > /dev/null
  "$build/tests/fuzz/fuzz_bag_file" --seeds-from "$data/bags" --mutations 20 > /dev/null
  "$build/tests/fuzz/fuzz_map_file" --seeds-from "$data" --mutations 10 > /dev/null
  "$build/tests/fuzz/fuzz_cloud_file" --seeds-from "$data" --mutations 10 > /dev/null
  "$build/tests/fuzz/fuzz_mesh_file" --seeds-from "$data" --mutations 20 > /dev/null
else
  echo "sanitize.sh: $data/bags absent: the fuzz drivers are skipped" >&2
fi
echo "sanitize.sh: no sanitizer report ($sanitizers)"
