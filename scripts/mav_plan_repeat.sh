#!/usr/bin/env bash
# The main demo many times in a row, as a newcomer runs it: build/demos/mav_plan with its defaults and each
# planning time, on an idle machine and beside busy processes. A run counts as good when it exits 0 (an
# exact path that keeps the safety clearance was selected) and the smoothed path and the trajectory keep
# min(safety, selected path's clearance) - 1 cm, as mav_plan prints them.
#
#   scripts/mav_plan_repeat.sh [--runs N] [--times "0.05 0.1 1 5"] [--busy K] [--binary PATH] [-- mav_plan options]
#
# --busy K starts K processes that spin on a core for the whole run (the "busy machine" condition) and
# stops them at the end. Prints one line per planning time and exits 1 when any run was not good.
set -euo pipefail
cd "$(dirname "$0")/.."

runs=100
times="0.05 0.1 1 5"
busy=0
binary=build/demos/mav_plan
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs=${2:?--runs needs a number}; shift 2 ;;
    --times) times=${2:?--times needs a list}; shift 2 ;;
    --busy) busy=${2:?--busy needs a number}; shift 2 ;;
    --binary) binary=${2:?--binary needs a path}; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "mav_plan_repeat.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "mav_plan_repeat.sh: --runs must be a positive integer, got '$runs'" >&2; exit 2; }
[[ "$busy" =~ ^[0-9]+$ ]] || { echo "mav_plan_repeat.sh: --busy must be a non-negative integer, got '$busy'" >&2; exit 2; }
[ -x "$binary" ] || { echo "mav_plan_repeat.sh: no executable '$binary' (build first: bash scripts/mav.sh build)" >&2; exit 2; }

spinners=()
stop_spinners() { for p in "${spinners[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap stop_spinners EXIT
for ((k = 0; k < busy; k++)); do
  (while :; do :; done) &
  spinners+=($!)
done

safety=0.1 # mav_plan's default, unless the passed options set it
args=("$@")
for ((k = 0; k + 1 < ${#args[@]}; k++)); do
  [ "${args[k]}" = "--safety" ] && safety=${args[k + 1]}
done

work=$(mktemp -d)
trap 'stop_spinners; rm -rf "$work"' EXIT
status=0
for t in $times; do
  good=0; exits=0; worst=""
  for ((i = 0; i < runs; i++)); do
    rc=0
    "$binary" --svg "" --plan-time "$t" "$@" > "$work/out" 2>&1 || rc=$?
    [ "$rc" -eq 0 ] && exits=$((exits + 1))
    # selected, smoothed and trajectory clearances (m) from mav_plan's summary
    read -r selected smoothed trajectory < <(awk '
      /^selected:/   { for (i = 1; i <= NF; i++) if ($i == "clearance") s = $(i + 1) }
      /^smooth:/     { for (i = 1; i <= NF; i++) if ($i == "clearance") m = $(i + 1) }
      /^trajectory:/ { for (i = 1; i <= NF; i++) if ($i == "clearance") { t = $(i + 1); break } }
      END { print (s == "" ? "nan" : s), (m == "" ? "nan" : m), (t == "" ? "nan" : t) }' "$work/out")
    keeps=$(awk -v s="$selected" -v m="$smoothed" -v t="$trajectory" -v safety="$safety" 'BEGIN {
      b = (s < safety ? s : safety) - 0.01; print (m + 0 >= b && t + 0 >= b && s != "nan") ? 1 : 0 }')
    if [ "$rc" -eq 0 ] && [ "$keeps" -eq 1 ]; then
      good=$((good + 1))
    elif [ -z "$worst" ]; then
      worst="run $i: exit $rc, clearance selected $selected / smoothed $smoothed / trajectory $trajectory m"
    fi
  done
  printf 'time %s s, busy %d: %d of %d good (%d exit 0)%s\n' "$t" "$busy" "$good" "$runs" "$exits" \
    "${worst:+; first bad: $worst}"
  [ "$good" -eq "$runs" ] || status=1
done
exit $status
