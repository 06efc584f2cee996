#!/usr/bin/env bash
# Runs every test (after scripts/setup.sh has built ./build), then the library's unit tests
# again in an ASan/UBSan build (./build-asan). INSPECT3D_SANITIZE_TESTS=0 skips the second part.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${INSPECT3D_BUILD_DIR:-build}
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"
if [[ ${INSPECT3D_SANITIZE_TESTS:-1} == 1 ]]; then
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DINSPECT3D_SANITIZE=ON \
    -DINSPECT3D_BUILD_BENCH=OFF >/dev/null
  cmake --build build-asan -j "$(nproc)" --target test_core test_sim test_sl
  # The library's unit tests (labels = modules); the CLI tests are left to the normal build.
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -j "$(nproc)" -L '^(core|sim|sl)$'
fi
