#!/usr/bin/env bash
# Builds everything in ./build (scripts/setup.sh builds only the library and the CLI; this adds the
# tests and benchmarks), runs every test, then:
#  - the unit and CLI tests again in an ASan/UBSan build (./build-asan; INSPECT3D_SANITIZE_TESTS=0
#    skips it), the CLI tests running the sanitized inspect3d;
#  - every fuzz target for a short, fixed number of executions (./build-fuzz, clang + libFuzzer;
#    INSPECT3D_FUZZ_TESTS=0 skips it; docs/fuzzing.md has the long run).
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache keys on paths relative to the checkout, so another clone of the repo (CI's) reuses them.
export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1
build_dir=${INSPECT3D_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"
if [[ ${INSPECT3D_SANITIZE_TESTS:-1} == 1 ]]; then
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DINSPECT3D_SANITIZE=ON \
    -DINSPECT3D_BUILD_BENCH=OFF >/dev/null
  # The modules that read files or render (their tests carry the bad-input cases). register and
  # inspect add ~7 min of tests on 2 cores plus their build, more than CI's 40 min allow:
  # INSPECT3D_SANITIZE_ALL=1 adds them (docs/fuzzing.md).
  modules=(core sim cloud sl thermo apps)
  if [[ ${INSPECT3D_SANITIZE_ALL:-0} == 1 ]]; then modules+=(register inspect); fi
  cmake --build build-asan -j "$(nproc)" --target inspect3d_cli "${modules[@]/#/test_}"
  # The apps tests run build-asan/inspect3d.
  labels=$(IFS='|'; echo "${modules[*]}")
  # Cases that take 30-100 s under ASan and repeat, on more renders or trials, the code that a
  # lighter case of the same set runs (e.g. CalibrationUncertainty's 20 repeated calibrations vs
  # its single one; Fuse's library path vs FuseCli, which also covers the bad input). They still
  # run in the release pass above; INSPECT3D_SANITIZE_ALL=1 runs them here too.
  skip='^(CalibrationUncertainty\.SigmasPredictTheSpreadOfRepeatedCalibrations'
  skip+='|CharucoCalibrationSim\.AllCases|CalibrateRigFile\.CamerasOnlyMarksTheProjectorNotCalibrated'
  skip+='|Experiments\.PlaneStepsQuickMeasuresTheStepToAFewMicrometres'
  skip+='|PhaseMatchSim\.TwoAxisPhasePerPixelBeatsCellCentroids|Fuse\.PlacesTheHoleOnThePart'
  # The vdi2634 experiment's calibrations and renders: ~3 min in release, ~10x that under ASan;
  # its calibration and reconstruction code runs under ASan in the sl and apps cases above.
  skip+='|ExperimentVdi2634\.AllCases'
  # Quick registration and plain-inspection runs (renders + ICP from many starts): 20-70 s in
  # release; --case's refusal of a bad name still runs here.
  skip+='|Experiments\.CaseRunsOnlyTheSelectedCase'
  skip+='|ExperimentInspection\.QuickPlainEndCoverUsesTheMeshAndFindsTheChip)$'
  if [[ ${INSPECT3D_SANITIZE_ALL:-0} == 1 ]]; then skip='^$'; fi
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp \
    ctest --test-dir build-asan --output-on-failure -j "$(nproc)" -L "^($labels)\$" -E "$skip"
fi
if [[ ${INSPECT3D_FUZZ_TESTS:-1} == 1 ]]; then
  ./scripts/fuzz.sh --short
fi
