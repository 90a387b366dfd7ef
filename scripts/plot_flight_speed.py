#!/usr/bin/python3
"""Speed over time of one flight, from mav_fly's --csv (and its --json for the Gen cycles).

    scripts/plot_flight_speed.py flight.csv [--json flight.json] [--vmax V] [--title TEXT] [--out FILE]

The vehicle's speed |v| (m/s) at every recorded sample, the trajectory limit `--vmax` as a dashed line,
the time the Replanner was in its Wait state (holding position, between a failed Gen series and its retry)
shaded, and, with
--json, a tick for each Gen cycle (its start time). The output is a PNG or an SVG by its extension
(default: the CSV's name with .svg).
"""
import argparse
import csv
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_samples(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    needed = {"t", "vx", "vy", "vz", "state"}
    if not rows or not needed.issubset(rows[0]):
        sys.exit(f"{path}: not a mav_fly --csv file (needs columns {', '.join(sorted(needed))})")
    times, speeds, states = [], [], []
    for line, row in enumerate(rows, start=2):
        try:
            times.append(float(row["t"]))
            speeds.append(math.sqrt(sum(float(row[k]) ** 2 for k in ("vx", "vy", "vz"))))
        except ValueError:
            sys.exit(f"{path}:{line}: not a number in t, vx, vy or vz")
        states.append(row["state"])
    return times, speeds, states


def wait_spans(times, states):
    """[start, end) spans of consecutive samples in state Wait."""
    spans, start = [], None
    for t, s in zip(times, states):
        if s == "Wait" and start is None:
            start = t
        elif s != "Wait" and start is not None:
            spans.append((start, t))
            start = None
    if start is not None:
        spans.append((start, times[-1]))
    return spans


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("csv", help="mav_fly --csv file")
    parser.add_argument("--json", help="mav_fly --json file of the same flight (Gen cycle times)")
    parser.add_argument("--vmax", type=float, help="the trajectory speed limit (m/s) to draw")
    parser.add_argument("--title", default="", help="plot title")
    parser.add_argument("--out", help="output file (.svg or .png)")
    a = parser.parse_args()
    times, speeds, states = read_samples(a.csv)
    out = a.out or a.csv.rsplit(".", 1)[0] + ".svg"

    fig, ax = plt.subplots(figsize=(9, 3.6))
    for k, (t0, t1) in enumerate(wait_spans(times, states)):
        ax.axvspan(t0, t1, color="tab:orange", alpha=0.25, lw=0, label="Wait (holding)" if k == 0 else None)
    ax.plot(times, speeds, color="tab:blue", lw=1.4, label="speed |v|")
    if a.vmax:
        ax.axhline(a.vmax, color="black", ls="--", lw=1, label=f"vmax {a.vmax:g} m/s")
    if a.json:
        with open(a.json) as f:
            summary = json.load(f)
        starts = [t["time"] for t in summary.get("transitions", []) if t.get("to") == "Gen"]
        top = max(speeds + [a.vmax or 0.0]) * 1.08
        ax.plot(starts, [top] * len(starts), "|", color="tab:gray", ms=8, label="Gen cycle")
        average = summary.get("average_speed")
        if average is not None:
            ax.axhline(average, color="tab:green", ls=":", lw=1.2, label=f"average {average:.2f} m/s")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("speed (m/s)")
    ax.set_ylim(bottom=0.0)
    ax.set_xlim(times[0], times[-1])
    if a.title:
        ax.set_title(a.title)
    ax.legend(loc="lower center", ncol=5, fontsize=8, framealpha=0.9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out)
    print(out)


if __name__ == "__main__":
    main()
