#!/usr/bin/python3
"""AdaptiveRRTstar's tables from mav_benchmark output directories (docs/adaptive-rrtstar.md).

    scripts/adaptive_tables.py first  results/adaptive-first-paper-boxes
    scripts/adaptive_tables.py anytime results/adaptive-anytime-paper-boxes [results/adaptive-anytime-100ms-paper-boxes]
    scripts/adaptive_tables.py stages results/fig8-stages

Each directory's .log files are loaded with ompl_benchmark_statistics into DIR.db (Planner Arena's
format). Medians are over all runs, an unsolved run counting as +inf; ratios are to RRTstar in the same
logs. "first": OMPL's `time` of a run with cost threshold +inf (the definition of the time to the
first solution), the planner-reported time_to_first_solution column, collision checks and the first
solution's length, plus the median over worlds of the per-world ratio of medians. "anytime": cost after
0.1 s and 1 s (the best length reported by then, +inf without one) and the coefficient of variation of the
final cost over the runs of a world (solved runs, worlds with at least two; median over worlds). With a
second directory (0.1 s runs of the same protocol) the 0.1 s column comes from that one. "stages": the
Fig. 8 shares (mean over solved runs) of OMPL's `time`, and for planners that time themselves also of
their own solve() time.
"""
import math
import statistics
import sys

from collision_ratios import statistics_db

INF = float("inf")


def load(directory):
    con, worlds = statistics_db(directory)
    cols = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
    rows = con.execute("SELECT p.name, e.name, r.* FROM runs r JOIN plannerConfigs p ON r.plannerid = p.id "
                       "JOIN experiments e ON r.experimentid = e.id").fetchall()
    out = {}
    for row in rows:
        rec = dict(zip(cols, row[2:]))
        rec["world"] = row[1].rsplit("-seed", 1)[-1]
        name = row[0][len("geometric_"):] if row[0].startswith("geometric_") else row[0]
        out.setdefault(name, []).append(rec)
    return out, worlds


def num(v):
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else float(v)


def med(xs):
    return statistics.median(xs) if xs else None


def fmt(x, d=4):
    if x is None:
        return "-"
    if x == INF:
        return "+inf"
    return "%.*f" % (d, x)


def order(planners):
    pref = ["AdaptiveRRTstar", "RRTstar", "InformedRRTstar", "kBITstar", "BITstar"]
    return sorted(planners, key=lambda p: (pref.index(p) if p in pref else len(pref), p))


def first(directory):
    runs, worlds = load(directory)
    print("%s: %d worlds" % (directory, worlds))
    print("| planner | runs | success | median time (s) | / RRTstar | median per-world ratio | median time to "
          "first solution, reported (s) | / RRTstar | median CPU time to first solution (s) | / RRTstar "
          "| median per-world CPU ratio | median collision checks | / RRTstar | median first cost (m) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    ref = runs.get("RRTstar")

    def stats(rs):
        t = [num(r["time"]) if r["solved"] else INF for r in rs]
        tf = [num(r.get("time_to_first_solution")) if r["solved"] and num(r.get("time_to_first_solution"))
              is not None else INF for r in rs]
        cc = [num(r.get("collision_checks")) for r in rs if num(r.get("collision_checks")) is not None]
        fc = [num(r.get("first_solution_cost")) if num(r.get("first_solution_cost")) is not None
              else num(r.get("best_cost")) for r in rs if r["solved"]]
        return med(t), med(tf), med(cc), med([c for c in fc if c is not None]), med([cpu(r) for r in rs])

    def cpu(r):
        v = num(r.get("cpu_time_to_first_solution"))
        return v if r["solved"] and v is not None else INF

    rt, rtf, rcc, _, rcpu = stats(ref) if ref else (None, None, None, None, None)
    for p in order(runs):
        rs = runs[p]
        t, tf, cc, fc, tc = stats(rs)
        per_world, per_world_cpu = [], []
        if ref:
            for w in sorted({r["world"] for r in rs}):
                a = med([num(r["time"]) if r["solved"] else INF for r in rs if r["world"] == w])
                b = med([num(r["time"]) if r["solved"] else INF for r in ref if r["world"] == w])
                if a is not None and b and b != INF:
                    per_world.append(a / b)
                a = med([cpu(r) for r in rs if r["world"] == w])
                b = med([cpu(r) for r in ref if r["world"] == w])
                if a is not None and b and b != INF:
                    per_world_cpu.append(a / b)
        succ = sum(1 for r in rs if r["solved"]) / len(rs)
        print("| %s | %d | %.1f %% | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            p, len(rs), 100 * succ, fmt(t), fmt(t / rt, 3) if rt else "-", fmt(med(per_world), 3),
            fmt(tf), fmt(tf / rtf, 3) if rtf else "-", fmt(tc, 5), fmt(tc / rcpu, 3) if rcpu not in (None, INF) and tc != INF else "-",
            fmt(med(per_world_cpu), 3), fmt(cc, 0), fmt(cc / rcc, 2) if rcc else "-", fmt(fc, 2)))


def anytime(directory, short=None):
    runs, worlds = load(directory)
    shortruns, sworlds = load(short) if short else (None, 0)
    print("%s: %d worlds%s" % (directory, worlds, (" (0.1 s column: %s, %d worlds)" % (short, sworlds)) if short else ""))
    print("| planner | runs (1 s) | success in 1 s | median cost @0.1 s (m) | / RRTstar | runs (0.1 s) | median cost @1 s (m) "
          "| / RRTstar | CV of final cost (median over worlds) | / RRTstar |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")

    def cost(rs, key):
        return med([num(r.get(key)) if num(r.get(key)) is not None else INF for r in rs])

    def cv(rs):
        per = {}
        for r in rs:
            final = num(r.get("best_cost")) if num(r.get("best_cost")) is not None else num(r.get("solution_length"))
            if r["solved"] and final is not None:
                per.setdefault(r["world"], []).append(final)
        return med([statistics.pstdev(v) / statistics.mean(v) for v in per.values() if len(v) > 1])

    src01 = shortruns if shortruns else runs
    ref01 = cost(src01.get("RRTstar", []), "cost_at_100_ms") if "RRTstar" in src01 else None
    ref1 = cost(runs.get("RRTstar", []), "cost_at_1_s") if "RRTstar" in runs else None
    refcv = cv(runs["RRTstar"]) if "RRTstar" in runs else None
    for p in order(runs):
        rs = runs[p]
        c01 = cost(src01.get(p, []), "cost_at_100_ms")
        c1 = cost(rs, "cost_at_1_s")
        v = cv(rs)
        ratio = lambda a, b: fmt(a / b, 3) if a is not None and b not in (None, 0, INF) and a != INF else "-"
        succ = sum(1 for r in rs if r["solved"]) / len(rs)
        print("| %s | %d | %.1f %% | %s | %s | %d | %s | %s | %s | %s |" % (
            p, len(rs), 100 * succ, fmt(c01, 2), ratio(c01, ref01), len(src01.get(p, [])), fmt(c1, 2),
            ratio(c1, ref1), fmt(v, 4), ratio(v, refcv)))


def stages(directory):
    runs, worlds = load(directory)
    keys = ["collision_checking", "sampling", "nearest_neighbours", "rewiring", "other", "outside_solve"]
    print("%s: %d worlds" % (directory, worlds))
    print("| planner | runs | mean time (s) | " + " | ".join(k.replace("_", " ") for k in keys) +
          " | own solve() time (s) | shares of own solve(): " + " / ".join(k.replace("_", " ") for k in keys[:5]) + " |")
    print("|" + " --- |" * (5 + len(keys)))
    for p in order(runs):
        rs = [r for r in runs[p] if r["solved"]]
        row = "| %s | %d | %s |" % (p, len(rs), fmt(statistics.mean(num(r["time"]) for r in rs)))
        for k in keys:
            v = [num(r.get(k + "_share")) for r in rs if num(r.get(k + "_share")) is not None]
            row += " %s |" % (("%.1f %%" % (100 * statistics.mean(v))) if v else "-")
        own = [r for r in rs if num(r.get("rewiring_time")) is not None]
        if own:
            tot = [sum(num(r[k + "_time"]) for k in keys[:5]) for r in own]
            shares = []
            for k in keys[:5]:
                shares.append(statistics.mean(num(r[k + "_time"]) / t for r, t in zip(own, tot) if t > 0))
            row += " %s | %s |" % (fmt(statistics.mean(tot), 5), " / ".join("%.1f %%" % (100 * s) for s in shares))
        else:
            row += " - | - |"
        print(row)


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("first", "anytime", "stages"):
        sys.exit(__doc__)
    if sys.argv[1] == "first":
        for d in sys.argv[2:]:
            first(d)
    elif sys.argv[1] == "anytime":
        anytime(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
    else:
        for d in sys.argv[2:]:
            stages(d)
