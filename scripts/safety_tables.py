#!/usr/bin/python3
"""The safety tables (clearance objective) from mav_benchmark output directories (docs/parallel-plan.md, "Safety").

    scripts/safety_tables.py results/safety-forest --reference results/reference-forest [--safety 0.1]

Each directory's .log files are loaded with ompl_benchmark_statistics into DIR.db (Planner Arena's format).
Worlds whose start or goal is closer than the safety clearance (the experiments' start_clearance and
goal_clearance, or --skip-worlds for logs without them) have no safe path and are left out. Per checker and
planner:
- safe: runs whose selected path reaches the goal (no approximate solution) and keeps the safety clearance
  over its whole length (`solution keeps safety`, the dense check), of all runs;
- min clearance: the lowest `solution min clearance` over the runs, and its 1st percentile;
- length / c*: the median over worlds of the per-world median of `solution length` over c*, the shortest
  length any run of the reference directory reached in that world (10 s, length objective);
- gap: the median over worlds of (median length - c*), and for MultiRRTstar the ratio of that per-world gap
  to the single AdaptiveRRTstar's in the same world (median over worlds; the target is 0.6).
"""
import argparse
import statistics
import sys

from collision_ratios import statistics_db


def runs(directory, skip=()):
    con, _ = statistics_db(directory)
    columns = [r[1] for r in con.execute("PRAGMA table_info(experiments)")]
    # Worlds whose start or goal is closer than the safety clearance have no safe path (logs that record it).
    ends = ("e.start_clearance >= e.safety_clearance AND e.goal_clearance >= e.safety_clearance"
            if "start_clearance" in columns else "1")
    rows = con.execute(
        "SELECT e.checker, p.name, e.world_seed, r.approximate_solution, r.solved, r.solution_length, "
        "r.solution_min_clearance, r.solution_keeps_safety FROM runs r "
        "JOIN plannerConfigs p ON r.plannerid = p.id JOIN experiments e ON r.experimentid = e.id "
        "WHERE " + ends).fetchall()
    out = {}
    for checker, planner, world, approximate, solved, length, clearance, keeps in rows:
        if int(world) in skip:
            continue
        name = planner.replace("geometric_", "")
        out.setdefault((checker, name), []).append(
            {"world": int(world), "exact": bool(solved) and not approximate, "length": length,
             "clearance": clearance, "keeps": bool(keeps)})
    return out


def reference(directory):
    best = {}
    for (_, _), records in runs(directory).items():
        for r in records:
            if r["exact"] and r["length"] is not None:
                best[r["world"]] = min(best.get(r["world"], float("inf")), r["length"])
    return best


def per_world_median(records, key):
    by_world = {}
    for r in records:
        if r[key] is not None:
            by_world.setdefault(r["world"], []).append(r[key])
    return {w: statistics.median(v) for w, v in by_world.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("directory")
    parser.add_argument("--reference", required=True, help="directory of the 10 s length-objective runs")
    parser.add_argument("--skip-worlds", type=int, nargs="*", default=[],
                        help="world seeds with no safe path (start or goal closer than the safety clearance), "
                             "for logs that do not record the ends' clearances")
    args = parser.parse_args()
    data = runs(args.directory, set(args.skip_worlds))
    cstar = reference(args.reference)
    print(f"{args.directory}: c* from {args.reference} ({len(cstar)} worlds)"
          + (f", worlds {args.skip_worlds} left out" if args.skip_worlds else ""))
    print("| checker | planner | safe exact | min clearance (m) | p1 clearance (m) | length / c* | gap to c* (m) "
          "| gap / single's |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for (checker, planner), records in sorted(data.items()):
        safe = sum(r["exact"] and r["keeps"] for r in records)
        clearances = sorted(r["clearance"] for r in records if r["clearance"] is not None)
        p1 = clearances[max(0, int(0.01 * len(clearances)) - 1)] if clearances else float("nan")
        lengths = per_world_median([r for r in records if r["exact"]], "length")
        ratios = [lengths[w] / cstar[w] for w in lengths if w in cstar]
        gap = per_world_gap(records, cstar)
        single = per_world_gap(data.get((checker, "AdaptiveRRTstar"), []), cstar)
        relative = "-"
        if planner != "AdaptiveRRTstar" and single:
            shares = [gap[w] / single[w] for w in gap if w in single and single[w] > 1e-9]
            relative = "%.3f (%d worlds)" % (statistics.median(shares), len(shares)) if shares else "-"
        print("| %s | %s | %d / %d (%.1f %%) | %.3f | %.3f | %.4f | %.3f | %s |" % (
            checker, planner, safe, len(records), 100.0 * safe / len(records),
            clearances[0] if clearances else float("nan"), p1,
            statistics.median(ratios) if ratios else float("nan"),
            statistics.median(gap.values()) if gap else float("nan"), relative))
    return 0


def per_world_gap(records, cstar):
    """{world: median exact length - c*} of one planner's runs."""
    lengths = per_world_median([r for r in records if r["exact"]], "length")
    return {w: lengths[w] - cstar[w] for w in lengths if w in cstar}


if __name__ == "__main__":
    sys.exit(main())
