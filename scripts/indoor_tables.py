#!/usr/bin/python3
"""The indoor tables (docs/adaptive-rrtstar.md, "Indoors: the guide path") from ompl_benchmark_statistics
databases of mav_benchmark runs with `checker = fcl, distance-field`:

    scripts/indoor_tables.py first   DB...   exact solutions within 1 s, median `time` and
                                             cpu_time_to_first_solution (unsolved = +inf), median first
                                             cost over solved runs; ratios to kBITstar in the same run
    scripts/indoor_tables.py anytime DB...   median cost after 0.1 s and 1 s (none = +inf); ratios to
                                             RRTstar and kBITstar

Split per checker by the experiment name (-fcl- / -distance-field-).
"""
import math, sqlite3, statistics, sys
INF = float("inf")
mode, dbs = sys.argv[1], sys.argv[2:]
data = {}
for db in dbs:
    con = sqlite3.connect(db)
    cols = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
    for row in con.execute("SELECT p.name, e.name, r.* FROM runs r JOIN plannerConfigs p ON r.plannerid=p.id JOIN experiments e ON r.experimentid=e.id"):
        rec = dict(zip(cols, row[2:]))
        name = row[0].replace("geometric_", "")
        checker = "distance-field" if "-distance-field-" in row[1] else ("fcl" if "-fcl-" in row[1] else "-")
        rec["world"] = row[1]
        data.setdefault((checker, name), []).append(rec)
def f(v):
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else float(v)
def med(xs):
    return statistics.median(xs) if xs else INF
def exact(r):
    return int(r.get("solved") or 0) == 1 and int(r.get("approximate_solution") or 0) == 0
checkers = sorted({k[0] for k in data})
for c in checkers:
    planners = sorted(p for (cc, p) in data if cc == c)
    print("checker", c)
    if mode == "first":
        tl = 1.0
        stats = {}
        for p in planners:
            rs = data[(c, p)]
            ok = [r for r in rs if exact(r) and f(r["time"]) is not None]
            t = med([f(r["time"]) if exact(r) else INF for r in rs])
            cpu = med([f(r["cpu_time_to_first_solution"]) if exact(r) and f(r.get("cpu_time_to_first_solution")) is not None else INF for r in rs])
            within = sum(1 for r in rs if exact(r) and f(r["time"]) <= tl)
            cost = med([f(r["first_solution_cost"]) or f(r["best_cost"]) for r in ok])
            stats[p] = (len(rs), within, t, cpu, cost)
        b = stats.get("kBITstar"); a = stats.get("AdaptiveRRTstar")
        print("| planner | runs | exact within 1 s | median time (s) | / BIT* | median CPU time (s) | / BIT* | median first cost (m, solved) | / BIT* |")
        print("|---|---|---|---|---|---|---|---|---|")
        for p, (n, w, t, cpu, cost) in stats.items():
            r = lambda x, y: ("%.3f" % (x / y)) if b and y not in (0, INF) and x != INF else "-"
            print("| %s | %d | %d (%.0f %%) | %s | %s | %s | %s | %.2f | %s |" % (p, n, w, 100.0 * w / n, "%.4f" % t if t != INF else "+inf", r(t, b[2]) if b else "-", "%.4f" % cpu if cpu != INF else "+inf", r(cpu, b[3]) if b else "-", cost, r(cost, b[4]) if b else "-"))
        m = stats.get("MultiRRTstar_n2")
        if m and a:
            print("MultiRRTstar_n2 / AdaptiveRRTstar: time %.3f, CPU %.3f" % (m[2] / a[2] if a[2] not in (0, INF) else float('nan'), m[3] / a[3] if a[3] not in (0, INF) else float('nan')))
    else:
        stats = {}
        for p in planners:
            rs = data[(c, p)]
            c01 = med([f(r["cost_at_100_ms"]) if f(r.get("cost_at_100_ms")) is not None else INF for r in rs])
            c1 = med([f(r["cost_at_1_s"]) if f(r.get("cost_at_1_s")) is not None else (f(r["best_cost"]) if exact(r) and f(r["best_cost"]) is not None else INF) for r in rs])
            succ = sum(1 for r in rs if exact(r))
            stats[p] = (len(rs), succ, c01, c1)
        print("| planner | runs | solved in 1 s | median cost @0.1 s (m) | median cost @1 s (m) | @1 s / RRTstar | @1 s / BIT* |")
        print("|---|---|---|---|---|---|---|")
        R = stats.get("RRTstar"); B = stats.get("kBITstar")
        for p, (n, s, c01, c1) in stats.items():
            rr = lambda x, y: ("%.3f" % (x / y)) if y not in (None, 0, INF) and x != INF else "-"
            print("| %s | %d | %d | %s | %s | %s | %s |" % (p, n, s, "%.3f" % c01 if c01 != INF else "+inf", "%.3f" % c1 if c1 != INF else "+inf", rr(c1, R[3]) if R else "-", rr(c1, B[3]) if B else "-"))
