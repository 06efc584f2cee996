#!/usr/bin/env bash
# Runs the whole CTest suite of ./build once per Embree instruction set this CPU supports, each
# forced through INSPECT3D_EMBREE_ISA (the CLI tests inherit it), and prints one line per ISA.
# CI runs the per-ISA ray-caster checks (tests/sim/embree_isa_test.cpp) on every push; this is
# the long form, for a new machine or an Embree upgrade. Usage: scripts/test_isas.sh [ISA ...]
set -uo pipefail
cd "$(dirname "$0")/.."
build_dir=${INSPECT3D_BUILD_DIR:-build}
declare -A flag=([sse4.2]=sse4_2 [avx]=avx [avx2]=avx2 [avx512]=avx512f)
isas=("$@")
((${#isas[@]})) || isas=(sse4.2 avx avx2 avx512)
status=0
for isa in "${isas[@]}"; do
  if ! grep -q -w "${flag[$isa]:-none}" /proc/cpuinfo; then
    echo "isa $isa: skipped (this CPU lacks it)"
    continue
  fi
  log=$(mktemp)
  INSPECT3D_EMBREE_ISA=$isa ctest --test-dir "$build_dir" -j "$(nproc)" >"$log" 2>&1
  rc=$?
  echo "isa $isa: $(grep -E 'tests passed|tests failed' "$log" | tail -1) (exit $rc)"
  ((rc == 0)) || { grep -E '\*\*\*|Failed|Exception' "$log" | head -20; status=1; }
  rm -f "$log"
done
exit $status
