#!/usr/bin/env bash
# Builds the libFuzzer targets of the readers (fuzz/, clang, ./build-fuzz) and runs each of them,
# one at a time on one core. docs/fuzzing.md explains the targets and how to reproduce a finding.
#
#   scripts/fuzz.sh --short [TARGET...]     20 000 executions each, seed 1 (part of the test command)
#   scripts/fuzz.sh --long [N] [TARGET...]  N executions each (default 1 000 000)
#   options: --json         print one JSON object {target: {executions, findings, exec_per_s}}
#            --no-build     use the existing build-fuzz as it is
#            --artifacts D  where crashing inputs and logs go (default build-fuzz/artifacts)
#            --max-findings K   long runs: restart after a finding up to K times (default 5)
# The seed corpora fuzz/corpus/<target> are copied to a temporary directory, so the repository is
# never modified. Exit status: 0 no finding, 1 some finding, 2 usage or build error.
set -euo pipefail
cd "$(dirname "$0")/.."

all_targets=(ply pcd stl obj rig manifest sequence mat npy)
# Largest input per target: a few times the largest seed, enough for every header and record kind.
declare -A max_len=([ply]=16384 [pcd]=16384 [stl]=8192 [obj]=8192 [rig]=8192 [manifest]=16384
  [sequence]=4096 [mat]=16384 [npy]=4096)
declare -A dict=([ply]=ply [pcd]=pcd [stl]=stl [obj]=obj [rig]=json [manifest]=json
  [sequence]=json [mat]=mat [npy]=npy)

usage() {
  sed -n '5,12p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

mode="" runs=0 json=0 build=1 max_findings=5 targets=()
build_dir=${INSPECT3D_FUZZ_BUILD:-build-fuzz}
artifacts=""
while (($#)); do
  case $1 in
    --short) mode=short runs=20000 ;;
    --long)
      mode=long runs=1000000
      if [[ ${2:-} =~ ^[0-9]+$ ]]; then runs=$2; shift; fi
      ;;
    --json) json=1 ;;
    --no-build) build=0 ;;
    --artifacts) artifacts=${2:?--artifacts needs a directory}; shift ;;
    --max-findings) max_findings=${2:?--max-findings needs a number}; shift ;;
    -h | --help) usage ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; usage ;;
    *)
      [[ -n ${max_len[$1]:-} ]] || { echo "fuzz.sh: unknown target '$1' (${all_targets[*]})" >&2; exit 2; }
      targets+=("$1")
      ;;
  esac
  shift
done
[[ -n $mode ]] || usage
((${#targets[@]})) || targets=("${all_targets[@]}")
[[ $mode == short ]] && max_findings=1
artifacts=${artifacts:-$build_dir/artifacts}

if ((build)); then
  if [[ ! -f $build_dir/build.ninja ]]; then
    CXX=${INSPECT3D_FUZZ_CXX:-clang++} cmake -S . -B "$build_dir" -G Ninja \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DINSPECT3D_BUILD_FUZZ=ON -DINSPECT3D_BUILD_TESTS=OFF \
      -DINSPECT3D_BUILD_BENCH=OFF >/dev/null || exit 2
  fi
  cmake --build "$build_dir" -j "${INSPECT3D_FUZZ_JOBS:-2}" --target inspect3d_fuzz >/dev/null ||
    { echo "fuzz.sh: build of $build_dir failed (cmake --build $build_dir --target inspect3d_fuzz)" >&2; exit 2; }
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/inspect3d-fuzz-run.XXXXXX")
# The targets' per-process input files (fuzz_common.cpp): memory-backed when possible, and
# removed with the run, also those a crashed target leaves behind.
scratch_parent=/tmp
[[ -w /dev/shm ]] && scratch_parent=/dev/shm
scratch=$(mktemp -d "$scratch_parent/inspect3d-fuzz-scratch.XXXXXX")
trap 'rm -rf "$work" "$scratch"' EXIT
mkdir -p "$artifacts"

# stat N from libFuzzer's final statistics (printed at the end and after a crash) in log $1.
final_stat() { sed -n "s/^stat::$2: *\([0-9]*\).*/\1/p" "$1" | tail -1; }

# One libFuzzer process: $1 target, $2 runs, $3 seed, $4 log. Prints executions done.
run_once() {
  local t=$1 n=$2 seed=$3 log=$4 rc=0
  INSPECT3D_FUZZ_TMPDIR=$scratch ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=0:detect_leaks=1} \
    UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1} \
    "$build_dir/fuzz/fuzz_$t" -runs="$n" -seed="$seed" -max_len="${max_len[$t]}" \
    -dict="fuzz/dict/${dict[$t]}.dict" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="$artifacts/$t-" "$work/$t" >"$log" 2>&1 || rc=$?
  local done_runs
  done_runs=$(final_stat "$log" number_of_executed_units)
  echo "${done_runs:-0} $rc"
}

declare -A res_exec res_find res_rate
summary_fd=1
((json == 0)) || summary_fd=2  # stdout is the JSON object alone
any_finding=0
for t in "${targets[@]}"; do
  [[ -x $build_dir/fuzz/fuzz_$t ]] || { echo "fuzz.sh: $build_dir/fuzz/fuzz_$t missing" >&2; exit 2; }
  rm -rf "${work:?}/$t"
  cp -r "fuzz/corpus/$t" "$work/$t"
  executed=0 findings=0 attempt=0 summaries=""
  start=$(date +%s.%N)
  while ((executed < runs && findings < max_findings)); do
    log="$artifacts/$t-$mode-$attempt.log"
    read -r got rc < <(run_once "$t" $((runs - executed)) $((1 + attempt)) "$log")
    executed=$((executed + got))
    attempt=$((attempt + 1))
    if ((rc == 0)) && grep -q "^Done [0-9]* runs" "$log"; then break; fi
    findings=$((findings + 1))
    written=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
    summary=$(grep -m1 -E "^SUMMARY|ERROR: libFuzzer|broken promise|terminate called" "$log" || true)
    echo "fuzz.sh: $t finding after $executed executions: ${summary:-exit $rc} -> ${written:-no input saved} (log $log)" >&2
    ((got > 0)) || break  # no progress (e.g. the seeds themselves crash): do not loop
  done
  end=$(date +%s.%N)
  rate=$(awk -v n="$executed" -v a="$start" -v b="$end" 'BEGIN { printf "%.0f", n / (b - a) }')
  res_exec[$t]=$executed res_find[$t]=$findings res_rate[$t]=$rate
  ((findings == 0)) || any_finding=1
  printf 'fuzz_%-9s %9d executions  %3d findings  %6s exec/s  %s\n' "$t" "$executed" "$findings" \
    "$rate" "$([[ $findings == 0 ]] && echo ok || echo FINDING)" >&"$summary_fd"
done

if ((json)); then
  sep="{"
  for t in "${targets[@]}"; do
    printf '%s"%s": {"executions": %d, "findings": %d, "exec_per_s": %d}' "$sep" "$t" \
      "${res_exec[$t]}" "${res_find[$t]}" "${res_rate[$t]}"
    sep=", "
  done
  printf '}\n'
fi
((any_finding == 0)) || { echo "fuzz.sh: findings saved under $artifacts (reproduce: $build_dir/fuzz/fuzz_<target> FILE)" >&2; exit 1; }
