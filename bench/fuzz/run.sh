#!/usr/bin/env bash
# A libFuzzer campaign on the file readers: builds each target of tests/fuzz
# with clang-15, libFuzzer, ASan and UBSan (from the sources it needs, not
# the whole project), seeds it from the shared bags (through the GCC build's
# drivers: --write-seeds), runs it for SECONDS, and writes a summary with the
# executions, coverage and any crash (its input kept under OUT/<target>/).
#
#   bash bench/fuzz/run.sh [SECONDS=300] [OUT=out/fuzz]   (TARGETS="cdr bag_file map_file cloud_file mesh_file run_folder config_file")
#
# Needs: apt-get install clang-15 libfuzzer-15-dev, and build/ (tests/run.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-300}
out=${2:-out/fuzz}
build=${INCLINE_BUILD_DIR:-build}
bags=${INCLINE_BAGS:-../shared/data/bags}
clang=${CLANGXX:-clang++-15}
command -v "$clang" > /dev/null || { echo "no $clang: apt-get install clang-15 libfuzzer-15-dev" >&2; exit 1; }
mkdir -p "$out"
data=${INCLINE_DATA:-../shared/data}
# Each target: the sources it needs (not the whole project) and the seeds' folder.
bag_sources=(bench/eval/src/cdr.cpp bench/eval/src/rosbag.cpp bench/eval/src/rosbag_sqlite.cpp
             bench/eval/src/rosbag_mcap.cpp core/src/pose.cpp)
# The run-folder and config targets replay through the whole library (Embree
# and TBB not instrumented).
library_sources="$(ls core/src/*.cpp raycast/src/*.cpp mapping/src/*.cpp | tr '\n' ' ')
  bench/eval/src/run.cpp bench/eval/src/replay.cpp bench/eval/src/simulator.cpp
  bench/eval/src/world.cpp bench/eval/src/outdoor_world.cpp"
declare -A target_sources=(
  [cdr]="${bag_sources[*]}"
  [bag_file]="${bag_sources[*]}"
  [map_file]="$library_sources"  # the centroids loader lives with the map YAML's (map.cpp)
  [cloud_file]="mapping/src/point_source.cpp mapping/src/pcd_source.cpp mapping/src/voxelise.cpp
                mapping/src/octree_io.cpp core/src/mesh.cpp raycast/src/voxel_centroids.cpp"
  [mesh_file]="mapping/src/point_source.cpp mapping/src/pcd_source.cpp mapping/src/voxelise.cpp
               mapping/src/octree_io.cpp core/src/mesh.cpp raycast/src/voxel_centroids.cpp"
  [run_folder]="$library_sources"
  [config_file]="$library_sources"
)
declare -A target_seeds=([cdr]="$bags" [bag_file]="$bags" [map_file]="$data" [cloud_file]="$data"
                         [mesh_file]="$data" [run_folder]=. [config_file]=.)
# PCL (not instrumented: its own code is exercised, our checks before it are covered).
declare -A target_extra=(
  [cloud_file]="-Imapping/src $(pkg-config --cflags --libs pcl_io pcl_common 2>/dev/null) -lassimp -ltbb"
  [mesh_file]="-Imapping/src $(pkg-config --cflags --libs pcl_io pcl_common 2>/dev/null) -lassimp -ltbb"
  [map_file]="-DINCLINE_HAVE_EMBREE -Iraycast/src -Imapping/src -Icore/src
               $(pkg-config --cflags --libs pcl_io pcl_common 2>/dev/null) -lassimp -ltbb -lembree3"
  [run_folder]="-DINCLINE_HAVE_EMBREE -Iraycast/src -Imapping/src -Icore/src
                $(pkg-config --cflags --libs pcl_io pcl_common 2>/dev/null) -lassimp -ltbb -lembree3"
  [config_file]="-DINCLINE_HAVE_EMBREE -Iraycast/src -Imapping/src -Icore/src
                 $(pkg-config --cflags --libs pcl_io pcl_common 2>/dev/null) -lassimp -ltbb -lembree3"
)
flags=(-std=c++20 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
       -fno-sanitize-recover=undefined -Ibench/eval/include -Icore/include -Imapping/include
       -Iraycast/include -isystem /usr/include/eigen3)
libs=(-lsqlite3 -lz -lzstd -llz4 -lyaml-cpp -loctomap -loctomath)
# Assimp's readers leak what they were building when they throw on a
# malformed file (not ours to fix: tests/lsan.supp, with the reason).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/lsan.supp:print_suppressions=0}
summary="$out/summary.md"
{
  echo "# libFuzzer campaign, $(date -u +%Y-%m-%d), ${seconds} s per target"
  echo
  echo "| target | seeds | executions | exec/s | coverage (edges) | features | corpus | crashes |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
} > "$summary"
for target in ${TARGETS:-cdr bag_file map_file cloud_file mesh_file run_folder config_file}; do
  echo "== fuzz_$target: building with $clang" >&2
  upper=$(echo "$target" | tr a-z A-Z)
  # shellcheck disable=SC2086  # the sources are a word list
  "$clang" "${flags[@]}" -DINCLINE_FUZZ_"$upper" "tests/fuzz/fuzz_$target.cpp" \
    ${target_sources[$target]} ${target_extra[$target]:-} "${libs[@]}" -o "$out/fuzz_$target"
  corpus="$out/$target/corpus"
  rm -rf "$corpus" "$out/$target/crashes"
  mkdir -p "$corpus" "$out/$target/crashes"
  "$build/tests/fuzz/fuzz_$target" --seeds-from "${target_seeds[$target]}" --write-seeds "$corpus" >&2 || true
  seeds=$(ls "$corpus" | wc -l)
  echo "== fuzz_$target: $seeds seeds, $seconds s" >&2
  max_len=$([ "$target" = cdr ] && echo 65536 || echo 4000000)  # the real files are up to 3 MB
  # A unit slower than this is reported as a hang. The mesh target's seeds
  # include the paper world's 3.9 MB COLLADA, 6-7 s under ASan alone (0.5 s
  # without) and past 20 s beside other jobs: 60 s for it.
  unit_timeout=$([ "$target" = mesh_file ] && echo 60 || echo 20)
  set +e
  "$out/fuzz_$target" "$corpus" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout="$unit_timeout" \
    -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$out/$target/crashes/" \
    > "$out/$target/log.txt" 2>&1
  rc=$?
  set -e
  stats=$(grep -E "^#[0-9]+.*(DONE|pulse|NEW|REDUCE)" "$out/$target/log.txt" | tail -1)
  execs=$(grep -oE "stat::number_of_executed_units: *[0-9]+" "$out/$target/log.txt" | grep -oE "[0-9]+$" || echo "?")
  speed=$(grep -oE "stat::average_exec_per_sec: *[0-9]+" "$out/$target/log.txt" | grep -oE "[0-9]+$" || echo "?")
  cov=$(echo "$stats" | grep -oE "cov: [0-9]+" | grep -oE "[0-9]+" || echo "?")
  ft=$(echo "$stats" | grep -oE "ft: [0-9]+" | grep -oE "[0-9]+" || echo "?")
  corp=$(echo "$stats" | grep -oE "corp: [0-9]+" | grep -oE "[0-9]+" || echo "?")
  crashes=$(ls "$out/$target/crashes" | wc -l)
  echo "| fuzz_$target | $seeds | $execs | $speed | $cov | $ft | $corp | $crashes (exit $rc) |" >> "$summary"
done
cat "$summary"
