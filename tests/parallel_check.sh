#!/usr/bin/env bash
# scripts/parallel_benchmark.sh under GNU parallel on this machine: shards 0 and 2 of 3 of a tiny problem
# file must end in a failed merge naming the missing shard 1; the rerun of shard 1 alone (--only 1) must
# complete the merge, whose Planner Arena database then holds every run (sqlite3). Then a flight campaign
# of 2 seeds in 2 shards: shard 1 alone fails the merge, shard 0 after it completes the table of both
# flights (bench_flight --merge). Exits 77 (skipped) when GNU parallel is not installed.
#   tests/parallel_check.sh BIN_DIR [SCRIPTS_DIR]
set -euo pipefail
tests=$(cd "$(dirname "$0")" && pwd)
bin=$(cd "${1:?usage: parallel_check.sh BIN_DIR [SCRIPTS_DIR]}" && pwd)
scripts=$(cd "${2:-$(dirname "$0")/../scripts}" && pwd)
for p in parallel sqlite3; do
  command -v "$p" >/dev/null || { echo "SKIP: $p is not installed (Debian parallel, sqlite3)"; exit 77; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
cp "$tests/campaign/tiny.cfg" "$tmp/tiny.cfg"
expected=8 # 2 worlds x 2 planners x 2 runs
campaign() {
  bash "$scripts/parallel_benchmark.sh" --bin "$bin" --shards 3 --jobs 2 "$@" "$tmp/tiny.cfg" &>"$tmp/out.txt"
}
out() { cat "$tmp/out.txt"; }

! campaign --only 0,2 || fail "shards 0 and 2 of 3: the merge did not fail: $(cat "$tmp/out.txt")"
grep -q "1/3\|shard-1-of-3\|shard 1" "$tmp/out.txt" || fail "the merge did not name shard 1: $(out)"
campaign --only 1 || fail "the rerun of shard 1: $(cat "$tmp/out.txt")"
db=$(ls "$tmp"/out/*.db 2>/dev/null | head -1)
[ -n "$db" ] || fail "no database in $tmp/out: $(cat "$tmp/out.txt")"
runs=$(sqlite3 "$db" "SELECT COUNT(*) FROM runs")
[ "$runs" = "$expected" ] || fail "$db has $runs runs, expected $expected"
echo "GNU parallel: shards 0,2 of 3 then shard 1; the merge holds all $runs runs"

# A flight campaign: seeds 1 and 2 in two shards, merged by bench_flight --merge into one table of 2 flights.
flights() {
  (cd "$tmp" && bash "$scripts/parallel_benchmark.sh" --bin "$bin" --flight --shards 2 "$@" -- \
    --first-seed 1 --worlds 2 --conditions nominal --csv 'flights/f.shard-{K}-of-{N}.csv') \
    >"$tmp/out.txt" 2>&1
}
mkdir "$tmp/flights"
! flights --only 1 || fail "flight shard 1 of 2 alone: the merge did not fail: $(cat "$tmp/out.txt")"
grep -q "f.shard-0-of-2.csv" "$tmp/out.txt" || fail "the flight merge did not name shard 0's file: $(out)"
flights --only 0 || fail "flight shard 0 of 2: $(cat "$tmp/out.txt")"
grep -q "^| nominal | 2 | " "$tmp/out.txt" || fail "the merged flight table is not of 2 flights: $(out)"
echo "GNU parallel: flight shard 1 of 2, then 0; the merged table has both flights"
