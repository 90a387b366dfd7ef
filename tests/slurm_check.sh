#!/usr/bin/env bash
# A real single-node Slurm cluster: starts munged (a generated key), slurmctld and slurmd on localhost
# from a minimal slurm.conf in a temporary folder (the node's real CPUs and memory, proctrack/linuxproc,
# task/none, all state in the folder), then runs a benchmark campaign through scripts/slurm_benchmark.sh:
#   1. --submit 3 --array 0,2: shards 0 and 2 of a tiny problem file; the merge job that follows
#      (afterany) must fail and name the missing shard 1;
#   2. --submit 3 --array 1: the rerun of shard 1 alone; the merge must now succeed and the merged
#      Planner Arena database hold every run of the problem file (sqlite3);
#   3. --submit 2 --flight: bench_flight over 2 seeds in 2 shards; the merge job's table has both flights.
# Every daemon and job step it started is stopped on exit, also on failure. Exits 77 (skipped) when
# Slurm or munge is not installed, unless --install-packages installs them (Debian slurm-wlm, munge).
#   tests/slurm_check.sh [--install-packages] BIN_DIR [SCRIPTS_DIR]
set -euo pipefail
tests=$(cd "$(dirname "$0")" && pwd)
if [ "${1:-}" = --install-packages ]; then
  shift
  if ! command -v slurmd >/dev/null || ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
  fi
fi
bin=$(cd "${1:?usage: slurm_check.sh [--install-packages] BIN_DIR [SCRIPTS_DIR]}" && pwd)
scripts=$(cd "${2:-$(dirname "$0")/../scripts}" && pwd)
for p in munged slurmctld slurmd sbatch scontrol sinfo sqlite3; do
  command -v "$p" >/dev/null || {
    echo "SKIP: $p is not installed (Debian slurm-wlm, munge, sqlite3)"
    exit 77
  }
done
[ "$(id -u)" = 0 ] || { echo "SKIP: slurmd must run as root (it starts jobs as their users)"; exit 77; }

tmp=$(mktemp -d /tmp/mav-slurm.XXXXXX)
chmod 755 "$tmp"
export SLURM_CONF=$tmp/slurm.conf
started=$(date +%s)
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/log/*.log "$tmp"/run/slurm-*.out; do
    [ -f "$f" ] && { echo "== $f"; tail -15 "$f"; }
  done >&2
  exit 1
}
# Stops what this script started, by the pids it recorded: the job steps slurmd runs, then the daemons.
# shellcheck disable=SC2086 # the pid lists are split on purpose
cleanup() {
  set +e
  if [ -f "$tmp/slurmd.pid" ]; then
    scancel --full --quiet "--user=$(id -un)" 2>/dev/null
    steps=$(scontrol listpids 2>/dev/null | awk 'NR > 1 && $1 ~ /^[0-9]+$/ {print $1}')
    [ -n "$steps" ] && kill $steps 2>/dev/null
  fi
  daemons=$(cat "$tmp/slurmd.pid" "$tmp/slurmctld.pid" "$tmp/munge/munged.pid" 2>/dev/null)
  [ -n "$daemons" ] && kill $daemons 2>/dev/null
  alive=$daemons
  for _ in $(seq 50); do
    alive=$(for p in $alive; do kill -0 "$p" 2>/dev/null && echo "$p"; done)
    [ -z "$alive" ] && break
    sleep 0.1
  done
  [ -n "$alive" ] && kill -9 $alive 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP

# munge: a fresh key and socket in the folder.
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/log" "$tmp/run"
chmod 755 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
munged --force --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/socket" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/seed" ||
  fail "munged did not start"

# slurm.conf: this node as it is (slurmd -C), ports chosen at random so that other clusters do not clash.
node=$(slurmd -C | head -1)
name=$(sed 's/^NodeName=\([^ ]*\).*/\1/' <<<"$node")
port=$((20000 + RANDOM % 20000))
cat >"$SLURM_CONF" <<EOF
ClusterName=mavcheck
SlurmctldHost=$name(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=600
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=check Nodes=$name Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -i || fail "slurmctld did not start"
slurmd -N "$name" || fail "slurmd did not start"
for _ in $(seq 60); do
  [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break
  sleep 0.5
done
[ "$(sinfo -h -o %T)" = idle ] || fail "the node is not idle: $(sinfo -h -o '%T %E')"
echo "cluster up: $node ($(($(date +%s) - started)) s)"

cp "$tests/campaign/tiny.cfg" "$tmp/run/tiny.cfg"
expected=8 # 2 worlds x 2 planners x 2 runs

# state JOB: the job's state (of every task of an array job, one per line).
state() { scontrol -o show job "$1" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'; }
# wait_done JOB: waits until no task of JOB is pending or running, at most until 240 s after the start (the
# whole check stays under ctest's 300 s timeout, whose SIGKILL would leave the daemons running).
wait_done() {
  while [ "$(date +%s)" -lt $((started + 240)) ]; do
    ! state "$1" | grep -qE "PENDING|RUNNING|CONFIGURING|COMPLETING" && return 0
    sleep 0.5
  done
  fail "job $1 not done 240 s after the start: $(state "$1" | tr '\n' ' ')"
}
submit() { # ARRAY: submits shards ARRAY of 3 and the merge; sets job and merge
  local out
  out=$(cd "$tmp/run" && bash "$scripts/slurm_benchmark.sh" --submit 3 --array "$1" --bin "$bin" tiny.cfg) ||
    fail "slurm_benchmark.sh --submit 3 --array $1"
  read -r job merge <<<"$(tail -1 <<<"$out")"
  wait_done "$job"
  wait_done "$merge"
}

submit 0,2
[ "$(state "$job" | sort -u)" = COMPLETED ] || fail "shards 0 and 2 did not complete: $(state "$job")"
[ "$(state "$merge")" = FAILED ] || fail "the merge of 2 of 3 shards ended $(state "$merge"), expected FAILED"
grep -q "1/3\|shard-1-of-3\|shard 1" "$tmp/run/slurm-$merge-merge.out" ||
  fail "the merge did not name the missing shard 1: $(cat "$tmp/run/slurm-$merge-merge.out")"
echo "shards 0,2 of 3 ran; the merge failed naming shard 1"

submit 1
[ "$(state "$job")" = COMPLETED ] || fail "the rerun of shard 1 ended $(state "$job")"
[ "$(state "$merge")" = COMPLETED ] || fail "the merge of 3 shards ended $(state "$merge")"
db=$(ls "$tmp"/run/out/*.db 2>/dev/null | head -1)
[ -n "$db" ] || fail "no database in $tmp/run/out"
runs=$(sqlite3 "$db" "SELECT COUNT(*) FROM runs")
[ "$runs" = "$expected" ] || fail "$db has $runs runs, expected $expected"
for k in 0 1 2; do
  ls "$tmp"/run/out/*.shard-$k-of-3.log >/dev/null 2>&1 || fail "no log *.shard-$k-of-3.log of shard $k"
done
echo "shard 1 rerun; the merge holds all $runs runs ($(($(date +%s) - started)) s)"

# A flight campaign: seeds 1 and 2 in two array tasks, merged by bench_flight --merge into one table.
out=$(cd "$tmp/run" && bash "$scripts/slurm_benchmark.sh" --submit 2 --flight --bin "$bin" -- --first-seed 1 \
  --worlds 2 --conditions nominal --csv 'flights.shard-{K}-of-{N}.csv') || fail "slurm_benchmark.sh --flight"
read -r job merge <<<"$(tail -1 <<<"$out")"
wait_done "$job"
wait_done "$merge"
[ "$(state "$job" | sort -u)" = COMPLETED ] || fail "the flight shards ended $(state "$job")"
[ "$(state "$merge")" = COMPLETED ] || fail "the flight merge ended $(state "$merge")"
grep -q "^| nominal | 2 | " "$tmp/run/slurm-$merge-merge.out" ||
  fail "the merged flight table is not of 2 flights: $(cat "$tmp/run/slurm-$merge-merge.out")"
echo "flight campaign: 2 shards, the merged table has both flights ($(($(date +%s) - started)) s in all)"
