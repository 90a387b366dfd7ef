#!/usr/bin/python3
"""Issue 7's table: planning time with the distance-field backend over planning time with FCL, per
planner, from two mav_benchmark output directories with the same planners and seeds.

    scripts/collision_ratios.py results/collision-fcl-paper-boxes results/collision-distance-field-paper-boxes

Each directory's .log files are loaded with ompl_benchmark_statistics into DIR.db (Planner Arena's
format); the table is printed as markdown. A run's time is OMPL's `time` of a run stopped at the first solution (cost threshold +inf); an
unsolved run's time is the time limit.
"""
import glob
import os
import sqlite3
import statistics
import subprocess
import sys


def statistics_db(directory):
    """Converts directory/*.log into directory.db with ompl_benchmark_statistics (afresh); returns the open
    database and the number of logs (one per world)."""
    db = directory.rstrip("/") + ".db"
    if os.path.exists(db):
        os.remove(db)
    logs = sorted(glob.glob(os.path.join(directory, "*.log")))
    if not logs:
        sys.exit(f"no .log files in {directory}")
    subprocess.run(["ompl_benchmark_statistics", *logs, "-d", db], check=True, stdout=subprocess.DEVNULL)
    return sqlite3.connect(db), len(logs)


def load(directory):
    con, _ = statistics_db(directory)
    rows = con.execute(
        "SELECT plannerConfigs.name, experiments.name, runs.time, runs.solved "
        "FROM runs JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
        "JOIN experiments ON runs.experimentid = experiments.id").fetchall()
    out = {}
    for planner, experiment, time, solved in rows:
        world = experiment.rsplit("-seed", 1)[-1]
        out.setdefault(planner.replace("geometric_", ""), {})[world] = (time, bool(solved))
    return out


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    fcl, fast = load(sys.argv[1]), load(sys.argv[2])
    print("| planner | worlds | success FCL | success fast | median time FCL (s) | median time fast (s) "
          "| ratio of medians | median per-world ratio |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for planner in fcl:
        if planner not in fast:
            continue
        worlds = sorted(set(fcl[planner]) & set(fast[planner]), key=int)
        a = [fcl[planner][w] for w in worlds]
        b = [fast[planner][w] for w in worlds]
        ta, tb = [r[0] for r in a], [r[0] for r in b]
        per_world = [y / x for x, y in zip(ta, tb) if x > 0]
        print(f"| {planner} | {len(worlds)} | {100 * sum(r[1] for r in a) / len(a):.0f} % "
              f"| {100 * sum(r[1] for r in b) / len(b):.0f} % | {statistics.median(ta):.4f} "
              f"| {statistics.median(tb):.4f} | {statistics.median(tb) / statistics.median(ta):.3f} "
              f"| {statistics.median(per_world):.3f} |")


if __name__ == "__main__":
    main()
