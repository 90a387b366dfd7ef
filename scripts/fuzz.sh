#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, CMake option OMPL_MAV_FUZZ: clang-14, ASan+UBSan) and runs each for
# SECONDS (default 60) from its seed corpus (fuzz/corpus/TARGET) with its dictionary (fuzz/dict/). New corpus
# entries go to BUILD/corpus/TARGET, out of the repository; with MERGE=1 the inputs that add coverage are
# merged into fuzz/corpus/TARGET afterwards (libFuzzer -merge=1). A crash, a timeout (an input running over
# 25 s) or an out-of-memory (over 2 GB) stops that target, leaves its reproducer in BUILD/findings/TARGET/
# and fails the run. docs/fuzzing.md describes the targets.
#   scripts/fuzz.sh [SECONDS] [TARGET...]     TARGET: problem_file octomap command_line planning (default all)
# Environment: BUILD_DIR (default build-fuzz), JOBS (build jobs), BUILD_ONLY=1 (build, run nothing),
# FUZZ_SEED (libFuzzer's -seed: the same mutations on every run, as .ci/run uses; default a random seed).
# The clang packages: scripts/mav.sh fuzz installs them, then runs this script.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-60}
[ $# -gt 0 ] && shift
case "$seconds" in
  ''|*[!0-9]*) echo "usage: $0 [SECONDS] [problem_file|octomap|command_line|planning...]" >&2; exit 2 ;;
esac
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(problem_file octomap command_line planning)
for t in "${targets[@]}"; do
  [ -d "fuzz/corpus/$t" ] || { echo "$0: unknown target '$t'" >&2; exit 2; }
done

build=${BUILD_DIR:-build-fuzz}
jobs=${JOBS:-$(nproc)}
export CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER:-$(command -v ccache || true)}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DOMPL_MAV_FUZZ=ON \
  -DOMPL_MAV_BUILD_TESTS=OFF -DOMPL_MAV_BUILD_DEMOS=OFF >/dev/null
cmake --build "$build" -j "$jobs" --target fuzz_targets
[ "${BUILD_ONLY:-0}" = 1 ] && exit 0

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
summary=()
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t" findings="$build/findings/$t" log="$build/logs/$t.log"
  mkdir -p "$corpus" "$findings" "$(dirname "$log")"
  dict=()
  [ -f "fuzz/dict/$t.dict" ] && dict=(-dict="fuzz/dict/$t.dict")
  [ -n "${FUZZ_SEED:-}" ] && dict+=(-seed="$FUZZ_SEED")
  echo "fuzz_$t: ${seconds} s (log $log)"
  if ! "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=25 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$findings/" "${dict[@]}" "$corpus" "fuzz/corpus/$t" >"$log" 2>&1; then
    echo "fuzz_$t: FINDING (reproducer in $findings/):" >&2
    grep -E "ERROR|SUMMARY|Test unit written|deadly signal|timeout|out-of-memory" "$log" | head -20 >&2 || true
    status=1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  size=$(find "$corpus" "fuzz/corpus/$t" -type f | wc -l)
  summary+=("$(printf '%-14s %12s executions, %6s corpus files (seeds and new)' "$t" "${runs:-?}" "$size")")
  if [ "${MERGE:-0}" = 1 ]; then
    "$build/fuzz/fuzz_$t" -merge=1 "fuzz/corpus/$t" "$corpus" >>"$log" 2>&1
  fi
done
printf '%s\n' "${summary[@]}"
exit $status
