#!/usr/bin/env bash
# Runs every executable in demos/ with good and bad command lines and checks the exit status and the
# message (docs/command-line.md): --help exits 0, a bad command line exits 2 naming the option and the value.
#   tests/command_line_check.sh BUILD/demos
set -uo pipefail
bin=${1:?usage: command_line_check.sh DEMOS_DIR}
failures=0
cases=0

# expect STATUS TEXT PROGRAM ARGS...: PROGRAM ARGS exits with STATUS within 20 s and prints TEXT (stdout or
# stderr; empty TEXT checks the status only).
expect() {
  local status=$1 text=$2 program=$3
  shift 3
  local out rc
  out=$(timeout 20 "$bin/$program" "$@" 2>&1)
  rc=$?
  cases=$((cases + 1))
  if [ "$rc" != "$status" ] || [[ "$out" != *"$text"* ]]; then
    echo "FAIL: $program $* -> exit $rc (expected $status), output:"
    echo "$out" | head -5
    echo "  expected to contain: $text"
    failures=$((failures + 1))
  fi
}

programs="mav_plan mav_fly mav_benchmark parallel_plan_compare bench_flight bench_mapping bench_smoothing
          bench_trajectory bench_harness make_storey_map"
for p in $programs; do
  expect 0 "usage: $p" "$p" --help
  expect 0 "usage: $p" "$p" -h
  expect 2 "$p: unrecognised option '--no-such-option' (see --help)" "$p" --no-such-option
done
expect 0 "--benchmark_filter" bench_validity --help
expect 2 "bench_validity: unrecognised option '--no-such-option'" bench_validity --no-such-option

# The examples of bad input that the command line itself must refuse.
expect 2 "option '--worlds' expects a non-negative integer, got 'abc'" parallel_plan_compare --worlds abc
expect 2 "option '--queries' expects a non-negative integer, got '-1'" bench_mapping --scans 1 --queries -1
expect 2 "option '--map-resolution' must be in [0.02, 1], got '1e-9'" mav_fly --map-resolution 1e-9
expect 2 "option '--radius' must be in (0, 2], got '20'" mav_fly --radius 20
expect 2 "option '--radius' must be in (0, 2], got '25'" mav_plan --radius 25
expect 2 "option '--radius' must be in (0, 2], got '1e9'" mav_plan --radius 1e9
expect 2 "option '--vmax' must be in (0, 20], got '1e16'" mav_fly --vmax 1e16
expect 2 "option '--plan-time' must be in (0, 10], got '1e308'" mav_fly --plan-time 1e308
expect 2 "option '--plan-time' must be in (0, 3600], got '-1'" mav_plan --plan-time -1
expect 2 "option '--plan-time' must be in (0, 3600], got '1e308'" bench_smoothing --plan-time 1e308
expect 2 "option '--plan-time' expects a finite number, got 'nan'" bench_trajectory --plan-time nan
expect 2 "option '--instances' expects a non-negative integer, got '-1'" mav_plan --instances -1
expect 2 "option '--instances' must be an integer in [1, 64], got '0'" mav_fly --instances 0
expect 2 "option '--instances' expects a non-negative integer, got '1.5'" mav_plan --instances 1.5
expect 2 "option '--seed' expects a non-negative integer, got '-1'" mav_plan --seed -1
expect 2 "option '--seed' expects a non-negative integer, got 'abc'" bench_mapping --seed abc
expect 2 "option '--worlds' expects a non-negative integer, got 'abc'" bench_smoothing --worlds abc
expect 2 "option '--runs' must be an integer in [10, 1000000], got '5'" bench_harness --runs 5
expect 2 "option '--runs' must be an integer in [1, 100000], got '0'" parallel_plan_compare --runs 0
expect 2 "the required argument for option '--seed' is missing" mav_plan --seed
expect 2 "the required argument for option '--out' is missing" make_storey_map --out
expect 2 "the required argument for option '--seed' is missing" mav_fly --seed --quiet
expect 2 "unexpected value '1' (no option takes it; flags take no value)" bench_flight --json-all 1
expect 2 "option '--start' expects three numbers x y z, got '0 -2'" mav_fly --start 0 -2
expect 2 "option '--map' needs '--start X Y Z' and '--goal X Y Z'" mav_plan --map x.bt
expect 2 "option '--kinds' takes names among paper-boxes, forest, office, storeys, got 'moon'" \
  bench_smoothing --kinds forest,moon
expect 2 "option '--clock' must be one of thread_cpu, cpu, wall, deterministic, got 'moon'" bench_flight --clock moon
expect 2 "options '--dropout-length' and '--dropout-period' must be given together" mav_fly --dropout-length 1
expect 2 "a problem file (PROBLEM.cfg) is needed" mav_benchmark
expect 2 "unexpected argument 'b.cfg'" mav_benchmark a.cfg b.cfg
expect 2 "option '--shard' expects K/N with 0 <= K < N, got '2/2'" mav_benchmark --shard 2/2 a.cfg
expect 2 "'--shard' and '--list-shards' exclude each other" mav_benchmark --shard 0/2 --list-shards 2 a.cfg
expect 2 "option '--list-shards' must be an integer in [1, 1000000], got '0'" mav_benchmark --list-shards 0 a.cfg
expect 2 "option '--shard' expects K/N with 0 <= K < N, got '1'" bench_flight --shard 1
expect 2 "'--merge' needs the CSV files to merge" bench_flight --merge
# Negative coordinates are values: the map file is what fails here (exit 1), not the command line.
expect 1 "OctoMap file '/nonexistent.bt'" mav_plan --map /nonexistent.bt --start 0 -2 1 --goal -1 -1 1
expect 1 "cannot write '/nonexistent/x.csv'" bench_mapping --scans 1 --out /nonexistent/x.csv
# Old names are gone.
expect 2 "unrecognised option '--time'" mav_plan --time 1
expect 2 "unrecognised option '--planning-time'" mav_fly --planning-time 1
expect 2 "unrecognised option '--smoothing-time'" mav_fly --smoothing-time 1
expect 2 "unrecognised option '--output'" parallel_plan_compare --output x

echo "$cases cases, $failures failed"
[ "$failures" = 0 ]
