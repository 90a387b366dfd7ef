#!/usr/bin/env bash
# Sharded benchmark runs against the whole run (docs/benchmarks.md, "Sharding, seeds and resume"):
#   tests/shards_check.sh BUILD/demos SOURCE_DIR
# - for N = 1, 2, 3 and 7, the N shards of a tiny problem file, merged by scripts/merge_benchmark.py, hold
#   the runs of the whole run, run for run: the same experiments, planners, run indices and run seeds, and
#   (every planner here is deterministic for a fixed run seed in first-solution mode) the same solutions,
#   lengths and collision checks; the merged database has every run once; the shards' own logs load into
#   ompl_benchmark_statistics as they are;
# - --list-shards N lists every run once, in N consecutive blocks;
# - a missing shard log, or a shard killed while it runs, makes the merge fail naming that shard and its
#   experiment; rerunning that shard alone completes the set;
# - a rerun keeps complete logs and redoes an incomplete one, --force redoes everything;
# - a planner's runs are the same whatever ran before them;
# - an output directory that cannot be made, or a log name too long for the file system, fails with exit 1
#   naming the path; a problem file in the current directory without `output` writes there.
set -uo pipefail
bin=$(realpath "${1:?usage: shards_check.sh DEMOS_DIR SOURCE_DIR}")
src=$(realpath "${2:?usage: shards_check.sh DEMOS_DIR SOURCE_DIR}")
bench=$bin/mav_benchmark
merge="/usr/bin/python3 $src/scripts/merge_benchmark.py"
if [ ! -x /usr/bin/ompl_benchmark_statistics ]; then
  echo "ompl_benchmark_statistics is not installed (Debian package ompl-demos): skipped"
  exit 0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# problem NAME OUTPUT PLANNERS...: a tiny problem file (2 paper-boxes worlds at 0.2 m, distance-field,
# first solution, 2 runs; 30 s is a cap, not a budget).
problem() {
  local file=$1 output=$2
  shift 2
  {
    printf '[problem]\nname = tiny\nworld = paper-boxes\nworlds = 2\nresolution = 0.2\n'
    printf 'checker = distance-field\n[benchmark]\ntime_limit = 30\nrun_count = 2\nfirst_solution = true\n'
    printf 'output = %s\n[planner]\n' "$output"
    for p in "$@"; do printf '%s =\n' "$p"; done
  } >"$file"
}

# same_runs A B [PLANNER]: the logs of directory A and B hold the same runs (of PLANNER only, if given).
same_runs() {
  /usr/bin/python3 - "$1" "$2" "${3:-}" "$src/scripts" <<'EOF'
import glob, os, sys
sys.path.insert(0, sys.argv[4])
from merge_benchmark import Log
keys = ["run index INTEGER", "run seed INTEGER", "solved BOOLEAN", "solution length REAL",
        "collision checks INTEGER", "status ENUM"]
def runs(directory):
    out = {}
    for path in sorted(glob.glob(os.path.join(directory, "*.log"))):
        for name, _, _, rows, _, _ in Log(path).planners:
            if sys.argv[3] and name != "geometric_" + sys.argv[3]:
                continue
            out[(os.path.basename(path), name)] = [tuple(row.get(k) for k in keys) for row in rows]
    return out
a, b = runs(sys.argv[1]), runs(sys.argv[2])
if a != b or not a:
    print("runs differ:\n  %s\n  %s" % (sorted(a.items()), sorted(b.items())))
    sys.exit(1)
print("%d planner blocks, %d runs alike" % (len(a), sum(len(v) for v in a.values())))
EOF
}

cd "$work" || exit 1
planners="astar adaptiverrtstar rrtstar"
# shellcheck disable=SC2086
problem whole.cfg whole $planners
"$bench" whole.cfg >/dev/null || fail "the whole run failed"
[ "$(ls whole/*.log | wc -l)" = 2 ] || fail "the whole run wrote $(ls whole/*.log | wc -l) logs, not 2"

for n in 1 2 3 7; do
  # shellcheck disable=SC2086
  problem "n$n.cfg" "n$n" $planners
  listed=$("$bench" --list-shards "$n" "n$n.cfg")
  [ "$(echo "$listed" | tail -n +2 | wc -l)" = 12 ] || fail "--list-shards $n lists $(echo "$listed" | wc -l) lines"
  # consecutive blocks: the shard column never decreases, and every shard has 12/N rounded runs
  echo "$listed" | tail -n +2 | awk -v n="$n" '$1 < last || $1 >= n { bad = 1 } { last = $1; c[$1]++ }
    END { for (k = 0; k < n; k++) if (c[k] < int(12 / n) || c[k] > int((12 + n - 1) / n)) bad = 1; exit bad }' ||
    fail "--list-shards $n is not $n consecutive balanced blocks"
  for ((k = 0; k < n; k++)); do
    "$bench" --shard "$k/$n" "n$n.cfg" >/dev/null || fail "shard $k/$n failed"
  done
  out=$($merge "n$n" "$n" 2>&1) || fail "merge of $n shards failed: $out"
  same_runs whole "n$n/merged-of-$n" || fail "the $n shards' runs differ from the whole run's"
  runs=$(/usr/bin/python3 -c "import sqlite3; c = sqlite3.connect('n$n/tiny.db'); \
print(c.execute('select count(*), count(distinct experimentid) from runs').fetchone())")
  [ "$runs" = "(12, 2)" ] || fail "the database of $n shards holds (runs, experiments) $runs, not (12, 2)"
  [ "$n" = 7 ] || continue
  # the shards' own logs (some planners, some runs each) load as they are
  rm -f "n$n/shards.db"
  shard_logs=$(ls "n$n"/*.log)
  # shellcheck disable=SC2086
  /usr/bin/ompl_benchmark_statistics $shard_logs -d "n$n/shards.db" >/dev/null 2>&1 ||
    fail "ompl_benchmark_statistics refused the logs of $n shards"
  runs=$(/usr/bin/python3 -c "import sqlite3; print(sqlite3.connect('n$n/shards.db').execute('select count(*) from runs').fetchone()[0])")
  [ "$runs" = 12 ] || fail "the $n shards' own logs hold $runs runs, not 12"
  # merging again replaces the database: still every run once
  $merge "n$n" "$n" >/dev/null 2>&1 || fail "second merge of $n shards failed"
  runs=$(/usr/bin/python3 -c "import sqlite3; print(sqlite3.connect('n$n/tiny.db').execute('select count(*) from runs').fetchone()[0])")
  [ "$runs" = 12 ] || fail "a second merge of $n shards left $runs runs, not 12"
done

# A missing shard is named with its experiments; rerunning it alone completes the set.
rm n3/tiny-seed1.shard-2-of-3.log
out=$($merge n3 3 2>&1)
rc=$?
[ "$rc" = 1 ] || fail "merge with a missing shard exited $rc, not 1"
[[ "$out" == *"shard 2/3 is missing 1 of its 1 experiment(s)"*"tiny-seed1 (no log n3/tiny-seed1.shard-2-of-3.log)"* ]] ||
  fail "merge did not name the missing shard: $out"
[[ "$out" != *"shard 0/3"* && "$out" != *"shard 1/3"* ]] || fail "merge named complete shards: $out"
out=$("$bench" --shard 2/3 n3.cfg) || fail "rerunning shard 2/3 failed"
$merge n3 3 >/dev/null 2>&1 || fail "merge after rerunning shard 2/3 failed"
same_runs whole n3/merged-of-3 >/dev/null || fail "the runs after rerunning shard 2/3 differ"

# A shard killed while it runs leaves no log (nor a partial one), and the merge names it.
problem killed.cfg killed rrtstar
sed -i 's/^first_solution = true/first_solution = false/; s/^worlds = 2/worlds = 1/' killed.cfg
timeout -s KILL 2 "$bench" --shard 0/2 killed.cfg >/dev/null 2>&1
[ -z "$(ls killed | grep -F .log)" ] || fail "a killed shard left $(ls killed)"
out=$($merge killed 2 2>&1)
[ $? = 1 ] && [[ "$out" == *"shard 0/2 is missing 1 of its 1 experiment(s)"*"tiny-seed0 (no log"* ]] ||
  fail "merge after a killed shard: $out"

# Resume: complete logs are kept; an incomplete one is redone; --force redoes everything.
before=$(stat -c %Y.%s whole/tiny-seed0.log whole/tiny-seed1.log)
sleep 1
out=$("$bench" whole.cfg) || fail "the rerun failed"
[[ "$out" == *"kept ./whole/tiny-seed0.log"*"kept ./whole/tiny-seed1.log"*"wrote 0 log(s)"* ]] ||
  fail "the rerun did not keep both logs: $out"
[ "$(stat -c %Y.%s whole/tiny-seed0.log whole/tiny-seed1.log)" = "$before" ] || fail "the rerun rewrote a log"
head -c 2000 whole/tiny-seed1.log >whole/cut && mv whole/cut whole/tiny-seed1.log
out=$("$bench" whole.cfg) || fail "the rerun after a cut log failed"
[[ "$out" == *"kept ./whole/tiny-seed0.log"*"wrote 1 log(s)"* ]] || fail "the rerun did not redo only the cut log: $out"
out=$("$bench" --force whole.cfg) || fail "--force failed"
[[ "$out" == *"wrote 2 log(s)"* && "$out" != *kept* ]] || fail "--force did not redo both logs: $out"
same_runs whole n1/merged-of-1 >/dev/null || fail "the forced rerun's runs differ from the first"
[ -z "$(ls whole | grep -F .tmp-)" ] || fail "temporary files left: $(ls whole)"

# A planner's runs do not depend on what ran before them.
problem alone.cfg alone rrtstar
"$bench" alone.cfg >/dev/null || fail "the rrtstar-only run failed"
same_runs whole alone RRTstar || fail "rrtstar's runs depend on the planners before it"

# Output errors name the path and exit 1; no `output` writes beside the problem file.
problem bad.cfg whole.cfg/sub astar
out=$("$bench" bad.cfg 2>&1)
rc=$?
[ "$rc" = 1 ] && [[ "$out" == *"cannot create the output directory"*"whole.cfg/sub"* ]] ||
  fail "an output under a file: exit $rc, $out"
long=$(printf 'x%.0s' $(seq 300))
problem long.cfg long astar
sed -i "s/^name = tiny/name = $long/" long.cfg
out=$("$bench" long.cfg 2>&1)
rc=$?
[ "$rc" = 1 ] && [[ "$out" == *"cannot write './long/$long"* ]] || fail "a 300-character name: exit $rc, $out"
mkdir here && problem here/tiny.cfg . astar && sed -i '/^output = /d' here/tiny.cfg
out=$(cd here && "$bench" tiny.cfg 2>&1) || fail "a problem file in the current directory without output: $out"
[ -f here/tiny-seed0.log ] && [ -f here/tiny-seed1.log ] || fail "no logs beside the problem file: $(ls here)"

if [ "$failures" -ne 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "sharded runs match the whole run for N = 1, 2, 3, 7; merge, resume and output checks pass"
