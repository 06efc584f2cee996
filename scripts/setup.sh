#!/usr/bin/env bash
# Installs what is missing (Debian 12 packages only), configures inspect3d in ./build and builds
# the library and the CLI (build/inspect3d, all the demo needs); scripts/test.sh builds the tests
# and benchmarks. Idempotent: a second run installs nothing and rebuilds only what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake ninja-build pkg-config git ccache clang libclang-rt-dev
  libeigen3-dev libopencv-dev libopencv-contrib-dev libembree-dev libtbb-dev libnanoflann-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libtinyobjloader-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev python3 python3-numpy python3-opencv python3-open3d
  libocct-data-exchange-dev libocct-modeling-algorithms-dev chromium libhdf5-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build_dir=${INSPECT3D_BUILD_DIR:-build}
# ccache keys on paths relative to the checkout, so another clone of the repo (CI's) reuses them.
export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j "$(nproc)" --target inspect3d_cli
echo "setup: built $build_dir/inspect3d"
