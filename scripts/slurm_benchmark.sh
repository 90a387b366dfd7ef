#!/usr/bin/env bash
# A benchmark campaign on Slurm (docs/benchmarks.md, "Campaigns on many machines").
#
# As an sbatch array-job script, one task per shard: task K of N runs `mav_benchmark --shard K/N PROBLEM.cfg`
# (K = SLURM_ARRAY_TASK_ID; N from --shards, else SLURM_ARRAY_TASK_COUNT):
#   sbatch --array=0-2 scripts/slurm_benchmark.sh --shards 3 PROBLEM.cfg
# As the driver (--submit N): submits that array job, then the merge (scripts/merge_benchmark.py) as a job
# that depends on it with --dependency=afterany, so it runs and reports missing shards even when a task
# failed or was killed:
#   scripts/slurm_benchmark.sh --submit 3 [-p PARTITION] [-t TIME] [-c CPUS] [--mem MB] PROBLEM.cfg
#   scripts/slurm_benchmark.sh --submit 3 --array 1 PROBLEM.cfg          # rerun shard 1 of 3, merge again
# Flight campaigns (--flight): task K runs `bench_flight --shard K/N ARGS` instead; `{K}` and `{N}` in ARGS
# are replaced by the shard; ARGS must give each shard its --csv file, and the merge is `bench_flight
# --merge` of those files (the table of the whole run, naming missing seeds):
#   scripts/slurm_benchmark.sh --submit 4 --flight -- --worlds 100 --csv flights.shard-{K}-of-{N}.csv
#
# Options (both roles): --shards N; --bin DIR, the directory of mav_benchmark/bench_flight (default: the
# PATH, where the Debian package puts them; the driver also looks in the source tree's build/demos and
# passes the directory on to the tasks); --flight.
# Driver only: --submit N, --array LIST (the shards to submit, default 0-(N-1)), -p/--partition,
# -t/--time, -c/--cpus (per task), --mem (per task), --sbatch 'OPTIONS' (more sbatch options for the array
# job), --merge 'COMMAND' (the merge job's shell command instead of `scripts/merge_benchmark.py OUTPUT N`
# or `bench_flight --merge CSV...`; {N} is replaced), --dry-run (print the sbatch commands, submit nothing).
# The #SBATCH lines below are the array job's defaults; options on the sbatch command line override them.
#SBATCH --job-name=mav_benchmark
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

usage() {
  sed -n '2,/^# The #SBATCH/p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  exit 0
}
die() {
  echo "slurm_benchmark.sh: $*" >&2
  exit 2
}

shards="" submit="" array="" bin="${MAV_BIN:-}" flight=0 dry=0 sbatch_extra="" merge_override=""
sbatch_opts=()
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards=${2:?--shards needs N}; shift 2 ;;
    --submit) submit=${2:?--submit needs N}; shift 2 ;;
    --array) array=${2:?--array needs a list}; shift 2 ;;
    --bin) bin=${2:?--bin needs a directory}; shift 2 ;;
    --flight) flight=1; shift ;;
    -p|--partition) sbatch_opts+=(--partition="${2:?}"); shift 2 ;;
    -t|--time) sbatch_opts+=(--time="${2:?}"); shift 2 ;;
    -c|--cpus) sbatch_opts+=(--cpus-per-task="${2:?}"); shift 2 ;;
    --mem) sbatch_opts+=(--mem="${2:?}"); shift 2 ;;
    --sbatch) sbatch_extra=${2?}; shift 2 ;;
    --merge) merge_override=${2:?--merge needs a command}; shift 2 ;;
    --dry-run) dry=1; shift ;;
    -h|--help) usage ;;
    --) shift; break ;;
    -*) die "unknown option '$1' (--help)" ;;
    *) break ;;
  esac
done
positive() { [[ "$2" =~ ^[1-9][0-9]*$ ]] || die "$1 must be a positive integer, got '$2'"; }
[ -n "$shards" ] && positive --shards "$shards"
[ -n "$submit" ] && positive --submit "$submit"
if [ "$flight" = 0 ]; then
  [ $# -eq 1 ] || die "expected one problem file, got $# argument(s) (--help)"
  [ -f "$1" ] || die "problem file '$1' not found"
fi
program=mav_benchmark
[ "$flight" = 1 ] && program=bench_flight

# --- the driver: submit the array job and the merge ---------------------------------------------------
if [ -n "$submit" ]; then
  [ -z "$shards" ] || [ "$shards" = "$submit" ] || die "--shards $shards differs from --submit $submit"
  here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
  # shellcheck source=campaign_common.sh
  source "$here/campaign_common.sh"
  bin=$(find_program "$program" "$bin") || die "no $program on the PATH or in --bin DIR"
  task_args=(--shards "$submit" --bin "$bin")
  if [ "$flight" = 0 ]; then
    problem=$(absolute "$1")
    task_args+=("$problem")
    merge_cmd=$(printf '%q ' python3 "$here/merge_benchmark.py" "$(output_dir "$problem")" "$submit")
  else
    task_args+=(--flight -- "$@")
    # The shards' CSV files are relative to the submission directory, the tasks' working directory.
    merge_cmd=$(flight_merge_command "$bin" "$submit" "$@") || [ -n "$merge_override" ] ||
      die "--flight: give each shard its CSV, --csv FILE with {K} in FILE (or --merge 'COMMAND')"
  fi
  [ -n "$merge_override" ] && merge_cmd=${merge_override//\{N\}/$submit}
  # shellcheck disable=SC2206
  array_cmd=(sbatch --parsable --array="${array:-0-$((submit - 1))}" "${sbatch_opts[@]}" $sbatch_extra
             "$here/slurm_benchmark.sh" "${task_args[@]}")
  merge_sbatch=(sbatch --parsable --job-name=mav_merge --output=slurm-%j-merge.out)
  if [ "$dry" = 1 ]; then
    printf '%q ' "${array_cmd[@]}"; echo
    printf '%q ' "${merge_sbatch[@]}" --dependency=afterany:JOBID --wrap "$merge_cmd"; echo
    exit 0
  fi
  job=$("${array_cmd[@]}")
  job=${job%%;*}
  merge_job=$("${merge_sbatch[@]}" --dependency=afterany:"$job" --wrap "$merge_cmd")
  merge_job=${merge_job%%;*}
  echo "array job $job (shards ${array:-0-$((submit - 1))} of $submit), merge job $merge_job" \
       "(its report: slurm-$merge_job-merge.out)"
  echo "$job $merge_job"
  exit 0
fi

# --- one array task: shard K of N --------------------------------------------------------------------
[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || die "not an array task (no SLURM_ARRAY_TASK_ID): submit with" \
  "'sbatch --array=0-(N-1) $0 ...' or '$0 --submit N ...'"
k=$SLURM_ARRAY_TASK_ID
n=${shards:-${SLURM_ARRAY_TASK_COUNT:-}}
[ -n "$n" ] || die "no shard count: pass --shards N"
[ "$k" -lt "$n" ] || die "task $k is not a shard of $n: pass --shards N when the array is not 0-(N-1)"
# The executable: --bin DIR (the driver passes it), else the PATH's (the Debian package's).
if [ -z "$bin" ]; then
  command -v "$program" >/dev/null || die "$program is not on the PATH: pass --bin DIR"
  bin=$(dirname "$(command -v "$program")")
fi
[ -x "$bin/$program" ] || die "no executable $bin/$program"
echo "shard $k/$n on $(hostname): $bin/$program"
if [ "$flight" = 0 ]; then
  exec "$bin/$program" --shard "$k/$n" "$1"
fi
args=()
for a in "$@"; do
  a=${a//\{K\}/$k}
  args+=("${a//\{N\}/$n}")
done
exec "$bin/$program" --shard "$k/$n" "${args[@]}"
