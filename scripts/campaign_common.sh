# shellcheck shell=bash
# Shared by scripts/slurm_benchmark.sh and scripts/parallel_benchmark.sh (sourced, not run).

# absolute PATH: PATH made absolute (its directory must exist).
absolute() { echo "$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"; }

# output_dir PROBLEM.cfg: the problem file's [benchmark] output directory, absolute (relative to the file;
# the file's directory when it has no output key), where the shards' logs and the merge go.
output_dir() {
  local dir out
  dir=$(cd "$(dirname "$1")" && pwd)
  out=$(awk '/^[[:space:]]*\[/ { section = $0; gsub(/[][[:space:]]/, "", section); next }
             section == "benchmark" && /^[[:space:]]*output[[:space:]]*=/ {
               sub(/^[^=]*=[[:space:]]*/, ""); sub(/[[:space:]]*#.*/, ""); sub(/[[:space:]]+$/, "")
               print; exit }' "$1")
  case "$out" in
    "") echo "$dir" ;;
    /*) realpath -m "$out" ;;
    *) realpath -m "$dir/$out" ;;
  esac
}

# find_program NAME DIR: the directory holding executable NAME: DIR when given, else the PATH's, else the
# source tree's build/demos (next to scripts/). Prints nothing and fails when there is none.
find_program() {
  local dir=$2
  if [ -z "$dir" ]; then
    if command -v "$1" >/dev/null; then
      dir=$(dirname "$(command -v "$1")")
    else
      dir=$(dirname "${BASH_SOURCE[0]}")/../build/demos
    fi
  fi
  [ -x "$dir/$1" ] || return 1
  (cd "$dir" && pwd)
}

# flight_merge_command BIN_DIR N BENCH_FLIGHT_ARGS...: the shell command that merges a flight campaign's
# shards: `bench_flight --merge` of every shard's --csv file (the argument's {K} replaced by 0..N-1, {N} by
# N), with the arguments' --first-seed and --worlds so that it names the seeds missing. Fails when the
# arguments have no --csv FILE naming each shard's file with {K}.
flight_merge_command() {
  local bin=$1 n=$2 csv="" seeds=() files=() k f
  shift 2
  while [ $# -gt 0 ]; do
    case "$1" in
      --csv) csv=${2:-}; shift ;;
      --csv=*) csv=${1#--csv=} ;;
      --first-seed|--worlds) seeds+=("$1" "${2:-}"); shift ;;
      --first-seed=*|--worlds=*) seeds+=("$1") ;;
    esac
    shift
  done
  [[ "$csv" == *"{K}"* ]] || return 1
  for k in $(seq 0 $((n - 1))); do
    f=${csv//\{K\}/$k}
    files+=("$(realpath -m "${f//\{N\}/$n}")")
  done
  printf '%q ' "$bin/bench_flight" --merge "${seeds[@]}" "${files[@]}"
}
