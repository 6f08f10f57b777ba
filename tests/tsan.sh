#!/usr/bin/env bash
# ThreadSanitizer on the parallel code: the ray casters' tests (every
# backend on one thread and many, batched over TBB) and the localizer's
# (corrections, recovery and determinism on many threads), built with GCC's
# -fsanitize=thread (the lane kernels without target_clones: GCC resolves
# those before TSan starts) and run against a oneTBB built with TSan too.
#
#   bash tests/tsan.sh [BUILD_DIR=build-tsan]
#
# Debian's libtbb is not instrumented, so TSan sees none of its hand-offs
# and reports every parallel_for's result as a race (136 reports on the
# casters' threading tests alone); with an instrumented oneTBB (Debian's own
# source package, 2021.8, built here once into BUILD_DIR/tbb, or the folder
# INCLINE_TSAN_TBB names) those vanish and what remains is in
# tests/tsan.supp, each with its reason. Any other report fails the script.
# Not run by CI (it adds about 15 minutes); needs deb-src access to Debian
# (apt-get source) the first time.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-tsan}
tbb_lib=${INCLINE_TSAN_TBB:-}
if [[ -z $tbb_lib ]]; then
  tbb_lib=$(ls -d "$PWD/$build"/tbb/build/*_relwithdebinfo 2> /dev/null | head -1 || true)
fi
if [[ -z $tbb_lib || ! -e $tbb_lib/libtbb.so.12 ]]; then
  echo "tsan.sh: building oneTBB with ThreadSanitizer (Debian's source package)" >&2
  mkdir -p "$build/tbb"
  src_list=/etc/apt/sources.list.d/incline-tsan-src.sources
  if ! grep -rqs "deb-src" /etc/apt/sources.list /etc/apt/sources.list.d/; then
    printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: bookworm\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' > "$src_list"
    trap 'rm -f "$src_list"' EXIT
    apt-get update -qq
  fi
  (cd "$build/tbb" && apt-get source -qq onetbb > /dev/null)
  tbb_src=$(ls -d "$build"/tbb/onetbb-*/ | head -1)
  cmake -S "$tbb_src" -B "$build/tbb/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF -DTBBMALLOC_BUILD=OFF -DTBB_SANITIZE=thread > /dev/null
  cmake --build "$build/tbb/build" --parallel "$(nproc)" --target tbb > /dev/null
  tbb_lib=$(ls -d "$PWD/$build"/tbb/build/*_relwithdebinfo | head -1)
fi
export TSAN_OPTIONS="suppressions=$PWD/tests/tsan.supp halt_on_error=1 second_deadlock_stack=1"
export LD_LIBRARY_PATH="$tbb_lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DINCLINE_WARNINGS_AS_ERRORS=ON \
  -DINCLINE_SANITIZE=thread -DINCLINE_BUILD_PYTHON=OFF -DINCLINE_BUILD_BENCHMARKS=OFF > /dev/null
# The build lists the tests by running them (gtest discovery): the same
# environment.
cmake --build "$build" --parallel "$(nproc)" --target test_raycast test_localizer
"$build/tests/test_raycast" --gtest_brief=1
"$build/tests/test_localizer" --gtest_brief=1
echo "tsan.sh: no ThreadSanitizer report (oneTBB from $tbb_lib)"
