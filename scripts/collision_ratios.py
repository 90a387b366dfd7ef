#!/usr/bin/python3
"""The collision-backend table: planning time with the distance-field backend over planning time with FCL, per
planner, from one mav_benchmark output directory that ran both checkers (`checker = fcl, distance-field`,
demos/problems/collision-*.cfg), or from two directories with the same planners and seeds (FCL first).

    scripts/collision_ratios.py results/collision-paper-boxes
    scripts/collision_ratios.py results/old-fcl-run results/old-distance-field-run

Each directory's .log files are loaded with ompl_benchmark_statistics into DIR.db (Planner Arena's
format); the table is printed as markdown. Two times per run, both to the first solution (cost threshold
+inf): OMPL's `time` (an unsolved run counts as the time limit) and `cpu time to first solution` (the
process's CPU time to the planner's first solution report, which the load of a shared machine does not
inflate; an unsolved run has none and is left out of that median).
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
    """{checker: {planner: {world: (time, cpu, solved)}}} from one directory's logs."""
    con, _ = statistics_db(directory)
    rows = con.execute(
        "SELECT experiments.checker, plannerConfigs.name, experiments.world_seed, runs.time, "
        "runs.cpu_time_to_first_solution, runs.solved "
        "FROM runs JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
        "JOIN experiments ON runs.experimentid = experiments.id").fetchall()
    out = {}
    for checker, planner, world, time, cpu, solved in rows:
        out.setdefault(checker, {}).setdefault(planner.replace("geometric_", ""), {})[int(world)] = (
            time, cpu, bool(solved))
    return out


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else float("nan")


def main():
    if len(sys.argv) == 2:
        runs = load(sys.argv[1])
    elif len(sys.argv) == 3:
        runs = {**load(sys.argv[1]), **load(sys.argv[2])}
    else:
        sys.exit(__doc__)
    if "fcl" not in runs or "distance-field" not in runs:
        sys.exit(f"need runs of both checkers, found {sorted(runs)}")
    fcl, fast = runs["fcl"], runs["distance-field"]
    print("| planner | worlds | success FCL / fast | median `time` FCL / fast (s) | `time` ratio "
          "| median CPU to first solution FCL / fast (s) | CPU ratio | median per-world CPU ratio |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for planner in fcl:
        if planner not in fast:
            continue
        worlds = sorted(set(fcl[planner]) & set(fast[planner]))
        a = [fcl[planner][w] for w in worlds]
        b = [fast[planner][w] for w in worlds]
        ta, tb = median([r[0] for r in a]), median([r[0] for r in b])
        ca, cb = median([r[1] for r in a]), median([r[1] for r in b])
        per_world = median([y[1] / x[1] for x, y in zip(a, b) if x[1] and y[1] is not None])
        print(f"| {planner} | {len(worlds)} | {100 * sum(r[2] for r in a) / len(a):.0f} % / "
              f"{100 * sum(r[2] for r in b) / len(b):.0f} % | {ta:.4f} / {tb:.4f} | {tb / ta:.3f} "
              f"| {ca:.5f} / {cb:.5f} | {cb / ca:.3f} | {per_world:.3f} |")


if __name__ == "__main__":
    main()
