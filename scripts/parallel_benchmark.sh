#!/usr/bin/env bash
# A benchmark campaign without Slurm (docs/benchmarks.md, "Campaigns on many machines"): the N shards of a
# problem file run under GNU parallel (Debian `parallel`), on this machine or on several through ssh, then
# scripts/merge_benchmark.py merges their logs into one Planner Arena database and reports missing shards.
#   scripts/parallel_benchmark.sh --shards 8 [--jobs J] PROBLEM.cfg
#   scripts/parallel_benchmark.sh --shards 8 --sshlogin 4/node1,4/node2 PROBLEM.cfg
#   scripts/parallel_benchmark.sh --shards 8 --only 3 PROBLEM.cfg        # rerun shard 3 of 8, merge again
#   scripts/parallel_benchmark.sh --flight --shards 4 -- --worlds 100 --csv flights.shard-{K}-of-{N}.csv
# Options: --shards N (required); --jobs J, shards at a time per machine (default: its number of cores;
# a planner's own threads count too); --sshlogin LIST, GNU parallel's (the machines must see the problem
# file, the executables and the output directory at the same paths: a shared file system); --only LIST,
# the shards to run (comma-separated, default all); --bin DIR, the directory of mav_benchmark/bench_flight
# (default: the PATH's, else the source tree's build/demos); --flight, run `bench_flight --shard K/N ARGS`
# with {K} and {N} in ARGS replaced by the shard (ARGS must give each shard its --csv file, merged with
# `bench_flight --merge`); --merge 'COMMAND', the merge's shell command instead of
# `scripts/merge_benchmark.py OUTPUT N` or `bench_flight --merge CSV...` ({N} replaced); --no-merge.
# Exit status: 0 when every shard ran and the merge found them all, else non-zero.
set -euo pipefail

usage() {
  sed -n '2,/^# Exit status/p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  exit 0
}
die() {
  echo "parallel_benchmark.sh: $*" >&2
  exit 2
}

shards="" jobs="" sshlogin="" only="" bin="${MAV_BIN:-}" flight=0 merge=1 merge_override=""
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards=${2:?--shards needs N}; shift 2 ;;
    --jobs) jobs=${2:?--jobs needs J}; shift 2 ;;
    --sshlogin) sshlogin=${2:?--sshlogin needs a list}; shift 2 ;;
    --only) only=${2:?--only needs a list}; shift 2 ;;
    --bin) bin=${2:?--bin needs a directory}; shift 2 ;;
    --flight) flight=1; shift ;;
    --no-merge) merge=0; shift ;;
    --merge) merge_override=${2:?--merge needs a command}; shift 2 ;;
    -h|--help) usage ;;
    --) shift; break ;;
    -*) die "unknown option '$1' (--help)" ;;
    *) break ;;
  esac
done
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || die "--shards must be a positive integer, got '$shards'"
command -v parallel >/dev/null || die "GNU parallel is not installed (Debian package 'parallel')"
program=mav_benchmark
[ "$flight" = 1 ] && program=bench_flight
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=campaign_common.sh
source "$here/campaign_common.sh"
bin=$(find_program "$program" "$bin") || die "no $program on the PATH or in --bin DIR"

if [ -n "$only" ]; then
  IFS=, read -r -a ks <<<"$only"
  for k in "${ks[@]}"; do
    if ! [[ "$k" =~ ^[0-9]+$ ]] || [ "$k" -ge "$shards" ]; then
      die "--only: '$k' is not a shard of $shards"
    fi
  done
else
  mapfile -t ks < <(seq 0 $((shards - 1)))
fi

popts=(--will-cite --line-buffer --tagstring 'shard {}')
[ -n "$jobs" ] && popts+=(--jobs "$jobs")
[ -n "$sshlogin" ] && popts+=(--sshlogin "$sshlogin" --workdir "$PWD")
status=0
if [ "$flight" = 0 ]; then
  [ $# -eq 1 ] || die "expected one problem file, got $# argument(s) (--help)"
  [ -f "$1" ] || die "problem file '$1' not found"
  problem=$(absolute "$1")
  parallel "${popts[@]}" "$(printf '%q' "$bin/$program")" --shard "{}/$shards" "$(printf '%q' "$problem")" \
    ::: "${ks[@]}" || status=$?
  merge_cmd=$(printf '%q ' python3 "$here/merge_benchmark.py" "$(output_dir "$problem")" "$shards")
else
  merge_cmd=$(flight_merge_command "$bin" "$shards" "$@") || [ "$merge" = 0 ] || [ -n "$merge_override" ] ||
    die "--flight: give each shard its CSV, --csv FILE with {K} in FILE (or --merge 'COMMAND', --no-merge)"
  # bench_flight's arguments with {K} and {N} replaced: {K} is GNU parallel's {} (the shard).
  args=()
  for a in "$@"; do
    q=$(printf '%q' "${a//\{N\}/$shards}")
    args+=("${q//\\\{K\\\}/\{\}}")
  done
  parallel "${popts[@]}" "$(printf '%q' "$bin/$program")" --shard "{}/$shards" "${args[@]}" \
    ::: "${ks[@]}" || status=$?
fi
[ -n "$merge_override" ] && merge_cmd=${merge_override//\{N\}/$shards}
[ "$status" = 0 ] || echo "parallel_benchmark.sh: $status shard(s) failed" >&2
if [ "$merge" = 1 ]; then
  bash -c "$merge_cmd" || status=1
fi
exit "$status"
