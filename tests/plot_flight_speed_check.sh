#!/usr/bin/env bash
# scripts/plot_flight_speed.py on a real flight: a deterministic 3 m/s forest flight by mav_fly, plotted to
# an SVG; a file that is not mav_fly's CSV is refused naming it. Exit 77 (skipped) without matplotlib.
set -euo pipefail
bin="$1"
script="$(dirname "$0")/../scripts/plot_flight_speed.py"
# Debian's interpreter (python3-matplotlib), the script's own #! line, before another python3 on the PATH
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" -c "import matplotlib" 2>/dev/null || exit 77
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
"$bin/mav_fly" --seed 2 --vmax 3 --amax 3 --clock deterministic --quiet \
  --csv "$dir/f.csv" --json "$dir/f.json" > /dev/null
"$py" "$script" "$dir/f.csv" --json "$dir/f.json" --vmax 3 --out "$dir/f.svg" > /dev/null
grep -q "<svg" "$dir/f.svg"
[ "$(wc -c < "$dir/f.svg")" -gt 10000 ] || { echo "FAIL: the SVG is nearly empty"; exit 1; }
echo "t,x" > "$dir/bad.csv"
if "$py" "$script" "$dir/bad.csv" --out "$dir/bad.svg" 2> "$dir/err"; then
  echo "FAIL: a CSV without velocity columns was plotted"; exit 1
fi
grep -q "bad.csv: not a mav_fly --csv file" "$dir/err" || { cat "$dir/err"; exit 1; }
echo "ok: $(wc -l < "$dir/f.csv") samples plotted"
