#!/usr/bin/python3
"""Plots and tables from a Planner Arena database made by ompl_benchmark_statistics from mav_benchmark logs.

    python3 scripts/plot_benchmark.py results.db [--out DIR] [--prefix NAME] [--table] [--baseline RRTstar ...]

Writes DIR/NAME-time-to-first-solution.png (box plots per planner, log scale) and, when the database has a
progress table with best costs, DIR/NAME-cost-over-time.png (median and quartiles of the best cost over
time per planner). With --table prints markdown tables: success, mean/median time to first solution and
ratios of medians (over solved runs) to each baseline; cost after 0.1 s and 1 s and its coefficient of variation when
recorded, with the coefficient of variation of the final length over the runs of each world (mean over
worlds); and the share of planning time per stage when the runs were timed by stage.
"""
import argparse
import math
import os
import sqlite3
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def planner_label(name):
    return name[len("geometric_"):] if name.startswith("geometric_") else name


def columns(conn, table):
    return {row[1] for row in conn.execute("PRAGMA table_info(%s)" % table)}


def load_runs(conn):
    cols = columns(conn, "runs")
    wanted = [c for c in ("time", "solved", "time_to_first_solution", "solution_length", "cost_at_100_ms",
                          "cost_at_1_s", "collision_checks", "collision_checking_share", "sampling_share",
                          "nearest_neighbours_share", "collision_checking_time", "sampling_time",
                          "nearest_neighbours_time", "rewiring_share", "other_share",
                          "outside_solve_share") if c in cols]
    query = "SELECT p.name, e.id, r.id, %s FROM runs r JOIN plannerConfigs p ON r.plannerid = p.id " \
            "JOIN experiments e ON r.experimentid = e.id" % ", ".join("r." + c for c in wanted)
    runs = {}
    for row in conn.execute(query):
        record = dict(zip(wanted, row[3:]))
        record["experiment"] = row[1]
        record["run"] = row[2]
        runs.setdefault(planner_label(row[0]), []).append(record)
    return runs


def ordered(runs):
    preferred = ["GridAStar", "RRTstar", "InformedRRTstar", "kBITstar", "BITstar", "CForest", "AdaptiveRRTstar"]
    names = sorted(runs, key=lambda n: (preferred.index(n) if n in preferred else len(preferred), n))
    return names


def values(records, key, solved_only=True):
    out = []
    for r in records:
        if solved_only and not r.get("solved"):
            continue
        v = r.get(key)
        if v is not None and not (isinstance(v, float) and math.isnan(v)):
            out.append(float(v))
    return out


def fmt(x, digits=4):
    if x is None:
        return "-"
    if x == 0 or 1e-3 <= abs(x) < 1e4:
        return ("%." + str(digits) + "g") % x
    return "%.3g" % x


def plot_times(runs, names, path):
    data = [values(runs[n], "time_to_first_solution") for n in names]
    keep = [(n, d) for n, d in zip(names, data) if d]
    if not keep:
        return False
    fig, ax = plt.subplots(figsize=(max(6, 1.3 * len(keep)), 4.5))
    ax.boxplot([d for _, d in keep], labels=[n for n, _ in keep], showfliers=True)
    ax.set_yscale("log")
    ax.set_ylabel("time to first solution (s)")
    ax.grid(True, axis="y", which="both", alpha=0.3)
    plt.setp(ax.get_xticklabels(), rotation=20, ha="right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


def plot_costs(conn, runs, names, path):
    if "best_cost" not in columns(conn, "progress"):
        return False
    run_planner = {}
    for n in names:
        for r in runs[n]:
            run_planner[r["run"]] = n
    series = {}
    for runid, t, c in conn.execute("SELECT runid, time, best_cost FROM progress ORDER BY runid, time"):
        if runid in run_planner:
            series.setdefault(run_planner[runid], {}).setdefault(runid, []).append((t, c))
    if not series:
        return False
    tmax = max(t for per in series.values() for s in per.values() for t, _ in s)
    grid = [tmax * (i + 1) / 100.0 for i in range(100)]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for n in names:
        if n not in series:
            continue
        med, lo, hi, ts = [], [], [], []
        for t in grid:
            costs = []
            for s in series[n].values():
                known = [c for (ti, c) in s if ti <= t and c is not None]
                if known:
                    costs.append(known[-1])
            if len(costs) * 2 < len(series[n]):
                continue
            costs.sort()
            ts.append(t)
            med.append(statistics.median(costs))
            lo.append(costs[len(costs) // 4])
            hi.append(costs[(3 * len(costs)) // 4])
        if ts:
            line, = ax.plot(ts, med, label=n)
            ax.fill_between(ts, lo, hi, color=line.get_color(), alpha=0.2)
    if not ax.lines:
        plt.close(fig)
        return False
    ax.set_xlabel("time (s)")
    ax.set_ylabel("best path length (m)")
    ax.set_title("median and quartiles over runs (shown once half the runs have a solution)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


def print_tables(runs, names, baselines, experiments):
    print("Worlds (experiments): %d; runs per planner: %s. Means and medians are over solved runs unless said." % (
        experiments, ", ".join("%s %d" % (n, len(runs[n])) for n in names)))
    print()
    def censored_median(n):
        t = values(runs[n], "time_to_first_solution")
        all_runs = sorted(t + [math.inf] * (len(runs[n]) - len(t)))
        return statistics.median(all_runs) if all_runs else math.inf

    base = {b: censored_median(b) for b in baselines if b in runs and censored_median(b) < math.inf}
    head = "| planner | success | mean time to first solution (s) | median (s) | median, unsolved as > limit (s) |" + \
           "".join(" median / %s (unsolved as > limit) |" % b for b in base)
    print(head)
    print("|" + " --- |" * (5 + len(base)))
    for n in names:
        t = values(runs[n], "time_to_first_solution")
        solved = sum(1 for r in runs[n] if r.get("solved"))
        censored = sorted(t + [math.inf] * (len(runs[n]) - len(t)))
        overall = statistics.median(censored) if censored else None
        row = "| %s | %d/%d (%.0f %%) | %s | %s | %s |" % (
            n, solved, len(runs[n]), 100.0 * solved / max(1, len(runs[n])),
            fmt(statistics.mean(t)) if t else "-", fmt(statistics.median(t)) if t else "-",
            "> limit" if overall == math.inf else fmt(overall))
        for b, m in base.items():
            row += " %s |" % (fmt(overall / m, 3) if overall < math.inf and m > 0 else "-")
        print(row)
    cost_keys = [k for k in ("cost_at_100_ms", "cost_at_1_s") if any(values(runs[n], k, False) for n in names)]
    if cost_keys:
        print()
        print("| planner |" + "".join(" median %s (m) | runs with a path by then |" % k.replace("_", " ")
                                      for k in cost_keys) + " CV of final length over the runs of a world (mean over worlds) |")
        print("|" + " --- |" * (1 + 2 * len(cost_keys) + 1))
        for n in names:
            row = "| %s |" % n
            for k in cost_keys:
                v = values(runs[n], k, False)
                row += " %s | %d/%d |" % (fmt(statistics.median(v)) if v else "-", len(v), len(runs[n]))
            per_world = {}
            for r in runs[n]:
                if r.get("solved") and r.get("solution_length") is not None:
                    per_world.setdefault(r["experiment"], []).append(float(r["solution_length"]))
            cvs = [statistics.pstdev(v) / statistics.mean(v) for v in per_world.values() if len(v) > 1]
            row += " %s |" % (fmt(statistics.mean(cvs), 3) if cvs else "-")
            print(row)
    stage_keys = [k for k in ("collision_checking_share", "sampling_share", "nearest_neighbours_share",
                              "rewiring_share") if any(values(runs[n], k) for n in names)]
    if stage_keys:
        # "rest" is everything the measured stages did not take: for a planner that times its own stages
        # it splits into its own rest ("other") and the harness's time outside solve()
        print()
        print("| planner |" + "".join(" %s |" % k.replace("_share", "").replace("_", " ") for k in stage_keys) +
              " rest | of which other | of which outside solve |")
        print("|" + " --- |" * (4 + len(stage_keys)))
        for n in names:
            shares = []
            row = "| %s |" % n
            for k in stage_keys:
                v = values(runs[n], k)
                shares.append(statistics.mean(v) if v else None)
                row += " %s |" % (("%.1f %%" % (100 * shares[-1])) if v else "-")
            known = [s for s in shares if s is not None]
            row += " %s |" % (("%.1f %%" % (100 * (1 - sum(known)))) if known else "-")
            for k in ("other_share", "outside_solve_share"):
                v = values(runs[n], k) if values(runs[n], "outside_solve_share") else []
                row += " %s |" % (("%.1f %%" % (100 * statistics.mean(v))) if v else "-")
            print(row)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("database")
    parser.add_argument("--out", default=".", help="directory of the PNG files")
    parser.add_argument("--prefix", help="file name prefix (default: the database's name)")
    parser.add_argument("--table", action="store_true", help="print markdown tables")
    parser.add_argument("--baseline", nargs="*", default=["RRTstar", "GridAStar"],
                        help="planners the median ratios refer to")
    args = parser.parse_args()
    if not os.path.exists(args.database):
        sys.exit("plot_benchmark: no database '%s'" % args.database)
    conn = sqlite3.connect(args.database)
    runs = load_runs(conn)
    if not runs:
        sys.exit("plot_benchmark: '%s' has no runs" % args.database)
    names = ordered(runs)
    prefix = args.prefix or os.path.splitext(os.path.basename(args.database))[0]
    os.makedirs(args.out, exist_ok=True)
    written = []
    path = os.path.join(args.out, prefix + "-time-to-first-solution.png")
    if plot_times(runs, names, path):
        written.append(path)
    path = os.path.join(args.out, prefix + "-cost-over-time.png")
    if plot_costs(conn, runs, names, path):
        written.append(path)
    if args.table:
        experiments = conn.execute("SELECT COUNT(*) FROM experiments").fetchone()[0]
        print_tables(runs, names, args.baseline, experiments)
        print()
    for p in written:
        print("wrote " + p, file=sys.stderr)


if __name__ == "__main__":
    main()
