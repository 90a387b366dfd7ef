#!/usr/bin/env bash
# bench_flight --shard and --merge (docs/benchmarks.md, "Sharding, seeds and resume"):
#   tests/flight_shards_check.sh BUILD/demos
# - --merge of a run's CSV prints that run's table (the same figures; only the wall time is the flights' sum);
# - the rows of the whole run split as the shards split the seeds, merged, print the same table;
# - --shard 1/2 flies only its block of the seeds;
# - --merge refuses a flight given twice and names a missing seed; a bad --shard exits 2.
set -uo pipefail
bin=$(realpath "${1:?usage: flight_shards_check.sh DEMOS_DIR}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}
fly="$bin/bench_flight --first-seed 1 --worlds 2 --conditions nominal"
# the table without the wall time of its first line
table() { sed -E '1s/, [0-9]+ s wall//' "$1"; }

$fly --csv whole.csv >whole.txt 2>/dev/null || fail "the whole run failed"
"$bin/bench_flight" --merge whole.csv >merged.txt || fail "--merge whole.csv failed"
diff <(table whole.txt) <(table merged.txt) || fail "--merge of the whole run's rows prints another table"
# seed 1 is shard 0 of 2, seed 2 shard 1
head -1 whole.csv | tee a.csv >b.csv
grep '^"nominal",1,' whole.csv >>a.csv
grep '^"nominal",2,' whole.csv >>b.csv
"$bin/bench_flight" --merge a.csv b.csv >shards.txt || fail "--merge a.csv b.csv failed"
diff <(table whole.txt) <(table shards.txt) || fail "the merged shards' table differs from the whole run's"

# an indoor row: its shortest_path column gives the path over the shortest path in the merged table (a row
# of the whole run with shortest_path set to 0.8 of its path length reads 1.25)
python3 - whole.csv indoor.csv <<'PY' || fail "could not write the indoor rows"
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
rows[1][16] = repr(float(rows[1][6]) * 0.8)
csv.writer(open(sys.argv[2], "w"), quoting=csv.QUOTE_MINIMAL).writerows(rows[:2])
PY
"$bin/bench_flight" --merge indoor.csv >indoor.txt || fail "--merge indoor.csv failed"
grep -q "| 1.25, 1.25 |" indoor.txt || fail "the merged indoor row's path over shortest is not 1.25: $(tail -1 indoor.txt)"

$fly --shard 1/2 --csv s1.csv >/dev/null 2>&1 || fail "--shard 1/2 failed"
[ "$(tail -n +2 s1.csv | cut -d, -f1,2 | tr '\n' ' ')" = '"nominal",2 ' ] ||
  fail "--shard 1/2 flew $(tail -n +2 s1.csv | cut -d, -f2 | tr '\n' ' '), not seed 2"

out=$("$bin/bench_flight" --merge whole.csv a.csv 2>&1)
[ $? = 1 ] && [[ "$out" == *"seed 1 appears twice"* ]] || fail "a flight given twice: $out"
out=$("$bin/bench_flight" --merge --first-seed 1 --worlds 3 whole.csv 2>&1)
[ $? = 1 ] && [[ "$out" == *"seeds missing from the files given: 3"* ]] || fail "a missing seed: $out"
out=$("$bin/bench_flight" --shard 2/2 2>&1)
[ $? = 2 ] && [[ "$out" == *"option '--shard' expects K/N"* ]] || fail "--shard 2/2: $out"

if [ "$failures" -ne 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "bench_flight --shard and --merge checks pass"
