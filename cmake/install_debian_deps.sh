#!/usr/bin/env bash
# Installs every Debian 12 package incline needs to build, test and run.
# Run as root (or through sudo). Safe to run again: apt skips what is there.
set -euo pipefail

packages=(
  build-essential cmake ninja-build git pkg-config
  libeigen3-dev        # core
  libembree-dev        # raycast: Embree 3 BVH backend
  liboctomap-dev       # raycast + mapping: OctoMap reference backend and map files
  libtbb-dev           # raycast: batch parallelism
  libyaml-cpp-dev      # mapping: map YAML files
  libassimp-dev        # mapping: meshes (DAE, OBJ, STL, PLY) to build maps from
  libcairo2-dev fonts-dejavu-core   # eval: pictures (plots, map renders) and their font
  libpcl-dev           # mapping: PCD point clouds (about 3 minutes to install)
  libcli11-dev         # bindings: the incline CLI
  nlohmann-json3-dev   # bindings: JSON reports
  libsqlite3-dev libzstd-dev liblz4-dev zlib1g-dev   # eval: ROS 2 bags (SQLite3, MCAP chunks)
  libgtest-dev libgmock-dev libbenchmark-dev   # tests and benchmarks
  python3-dev pybind11-dev python3-numpy       # bindings: the Python module
  python3-pytest                               # its tests
  python3-yaml python3-pandas python3-matplotlib   # incline.sweep: specs, tables, plots
  python3-distributed python3-dask             # incline.sweep: runs on a Dask cluster
  clang-format         # lint target
  time                 # bench/outdoor_scale: GNU time for wall time and peak memory
  chromium             # tests: the report page rendered headless (about 1 minute to install)
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${packages[@]}"
