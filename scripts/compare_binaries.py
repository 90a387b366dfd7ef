#!/usr/bin/python3
"""AdaptiveRRTstar built from two commits on the same problems (docs/adaptive-rrtstar.md, the indoor
no-regression check): REGDIR=DIR scripts/compare_binaries.py first|anytime WORLD reads the .log files in
DIR/out-KIND-WORLD-base and DIR/out-KIND-WORLD-new (converted with ompl_benchmark_statistics) and prints
runs, exact solutions and medians (unsolved = +inf): `time`, cpu_time_to_first_solution and the first
cost (first), or the final cost (anytime, i.e. the cost after the time limit); ratios new / base.
"""
import math, sqlite3, statistics, subprocess, sys, glob, os
INF = float("inf")
kind, world = sys.argv[1], sys.argv[2]
def load(b):
    d = "%s/out-%s-%s-%s" % (os.environ.get("REGDIR", "/tmp/wtp/reg"), kind, world, b)
    db = d + ".db"
    if os.path.exists(db): os.remove(db)
    subprocess.run(["ompl_benchmark_statistics"] + sorted(glob.glob(d + "/*.log")) + ["-d", db], capture_output=True)
    con = sqlite3.connect(db)
    cols = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
    return [dict(zip(cols, r)) for r in con.execute("SELECT * FROM runs")]
def f(v):
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else float(v)
def exact(r): return int(r["solved"] or 0) == 1 and int(r["approximate_solution"] or 0) == 0
res = {}
for b in ("base", "new"):
    rs = load(b)
    if kind == "first":
        t = statistics.median([f(r["time"]) if exact(r) else INF for r in rs])
        cpu = statistics.median([f(r["cpu_time_to_first_solution"]) if exact(r) else INF for r in rs])
        cost = statistics.median([f(r["first_solution_cost"]) or f(r["best_cost"]) for r in rs if exact(r)])
        res[b] = (len(rs), sum(exact(r) for r in rs), t, cpu, cost)
    else:
        c = statistics.median([f(r["best_cost"]) if exact(r) else INF for r in rs])
        res[b] = (len(rs), sum(exact(r) for r in rs), c)
for b, v in res.items():
    print(b, v)
if kind == "first":
    print("ratios new/base: time %.3f CPU %.3f first cost %.4f" % (res["new"][2] / res["base"][2], res["new"][3] / res["base"][3], res["new"][4] / res["base"][4]))
else:
    print("ratio new/base: cost after 0.1 s %.4f" % (res["new"][2] / res["base"][2]))
