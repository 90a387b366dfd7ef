#!/usr/bin/env python3
"""Hostile and careless inputs against every executable in demos/ and every problem-file key.

    tests/hostile_inputs.py BUILD/demos [--verbose]

Command lines: every option each program lists in --help gets the bad values of its kind (a number X, an
integer N, a choice NAME, a point X Y Z, a flag): text, NaN, infinities, 1e308, an empty value, a missing
value, values just outside the range --help prints. Each must exit 2 within seconds with a message naming
the option. Problem files: every key of mav_benchmark's problem file and the parameters of the project's
planners get negative, zero, huge, NaN, infinite, textual, empty, duplicated and missing values; each must
exit 2 with "FILE:LINE: key 'KEY'" on stderr. A few whole-input cases (a start or goal in an obstacle, start
equal to goal, a byte order mark, spaced headers, missing and unreadable files) complete the set.
docs/reliability.md describes the kinds and the outcomes.
"""
import concurrent.futures
import os
import re
import subprocess
import sys
import tempfile

TIMEOUT = 20  # s per case; a parse error takes milliseconds
WORKERS = 4  # cases run at once

PROGRAMS = ["mav_plan", "mav_fly", "mav_benchmark", "parallel_plan_compare", "bench_flight",
            "bench_mapping", "bench_smoothing", "bench_trajectory", "bench_harness", "make_storey_map"]


class Runner:
    def __init__(self, bin_dir, verbose):
        self.bin = bin_dir
        self.verbose = verbose
        self.cases = 0
        self.failures = []
        self.pending = []
        self.cwd = None  # the programs run here: anything a wrongly accepted case writes goes there

    def run(self, program, args, stdin=None):
        try:
            p = subprocess.run([os.path.join(self.bin, program)] + args, capture_output=True, text=True,
                               timeout=TIMEOUT, errors="replace", stdin=subprocess.DEVNULL, cwd=self.cwd)
            return p.returncode, p.stdout + p.stderr
        except subprocess.TimeoutExpired:
            return "timeout", ""

    def expect(self, statuses, fragments, program, args):
        """PROGRAM ARGS exits with one of `statuses` and prints every fragment (run by finish())."""
        self.cases += 1
        self.pending.append((statuses, fragments, program, args))

    def check(self, case):
        statuses, fragments, program, args = case
        rc, out = self.run(program, args)
        ok = rc in statuses and all(f in out for f in fragments)
        report = ""
        if self.verbose or not ok:
            report = "%s: %s %s -> exit %s" % ("ok" if ok else "FAIL", program, " ".join(map(repr, args)), rc)
        if not ok:
            report += "\n  expected exit %s and %s; output: %s" % (statuses, fragments, out.strip()[-300:])
        return ok, report

    def finish(self):
        """Runs the pending cases, a few at a time; prints the failures."""
        with concurrent.futures.ThreadPoolExecutor(max_workers=WORKERS) as pool:
            for case, (ok, report) in zip(self.pending, pool.map(self.check, self.pending)):
                if report:
                    print(report)
                if not ok:
                    self.failures.append(case)
        self.pending = []


# ---- command lines ---------------------------------------------------------------------------------------

OPTION = re.compile(r"^  --([a-z0-9-]+)(?: ([A-Z][A-Z ]*[A-Z]|[A-Z]))?\s{2,}(.*)$")
RANGE = re.compile(r"([\[(])(-?[0-9.e+]+|2\^64), (-?[0-9.e+]+|2\^64)\)?\]?")


def options_of(runner, program):
    """[(name, value kind, help text)] from PROGRAM --help (wrapped help lines joined)."""
    rc, out = runner.run(program, ["--help"])
    if rc != 0:
        return []
    options = []
    for line in out.splitlines():
        m = OPTION.match(line)
        if m:
            options.append([m.group(1), m.group(2) or "", m.group(3)])
        elif options and line.startswith("    ") and line.strip():
            options[-1][2] += " " + line.strip()
    return [tuple(o) for o in options]


def range_of(help_text):
    """(lo, hi, lo closed) of the last range in the help text, or None."""
    found = None
    for m in re.finditer(r"([\[(])(-?[0-9][0-9.e+-]*), (-?[0-9][0-9.e+-]*|2\^64)([\])])", help_text):
        found = m
    if not found:
        return None
    hi = found.group(3)
    return float(found.group(2)), (2.0 ** 64 if hi == "2^64" else float(hi)), found.group(1) == "["


def number_cases(rng):
    bad = ["abc", "nan", "inf", "-inf", "1e308", "-1e308", "1e999", "", "1x", "0x10", "1,5", "--"]
    if rng:
        lo, hi, closed = rng
        bad.append(repr(hi + max(1.0, abs(hi))))
        if lo > -1e300:
            bad.append(repr(lo - max(1.0, abs(lo))) if closed else repr(lo))
    return bad


def integer_cases(rng):
    bad = ["abc", "-1", "1.5", "1e3", "", "nan", "18446744073709551616", "99999999999999999999999", "+1", " 1"]
    if rng:
        lo, hi, _ = rng
        if hi < 2.0 ** 63:
            bad.append(str(int(hi) + 1))
        if lo >= 1:
            bad.append(str(int(lo) - 1))
    return bad


def check_command_lines(runner):
    for program in PROGRAMS:
        options = options_of(runner, program)
        if not options:
            runner.failures.append((program, ["--help"]))
            print("FAIL: %s --help lists no options" % program)
            continue
        for name, kind, help_text in options:
            flag = "--" + name
            rng = range_of(help_text)
            if kind == "X":
                values = [[v] for v in number_cases(rng)]
            elif kind == "N":
                values = [[v] for v in integer_cases(rng)]
            elif kind == "NAME":
                values = [["no-such-name"], [""], ["--"]]
            elif kind == "X Y Z":
                values = [["1", "2"], ["1", "2", "abc"], ["nan", "0", "0"], ["1e308", "0", "0"],
                          ["inf", "0", "0"], ["1", "2", "3", "4"], []]
            elif kind == "":
                # a flag takes no value
                if name in ("help",):
                    continue
                # `--flag 1`: a usage error, or (programs with positional files, bench_flight --merge)
                # the word is read as a file that does not exist: exit 1
                runner.expect([1, 2], [], program, [flag, "1"])
                runner.expect([2], [], program, [flag + "=1"])
                continue
            else:
                continue  # FILE, DIR and other text: checked below per program
            for v in values:
                args = [flag] + v
                if v == ["--"] or v == []:
                    args = [flag] if v == [] else [flag, "--"]
                runner.expect([2], ["'" + flag + "'"], program, args)
        runner.expect([2], ["unrecognised option '--no-such-option'"], program, ["--no-such-option"])
        runner.expect([2], ["unrecognised option"], program, ["---"])
        runner.expect([2], [], program, ["-x"])
        runner.expect([2], ["--no-such-option"], program, ["--help", "--no-such-option"])
        runner.expect([2], [], program, ["\xff\xfe"])


def check_files(runner, tmp):
    """Input files that are missing, empty, directories or garbage: exit 1 naming the file."""
    empty = os.path.join(tmp, "empty.bt")
    open(empty, "w").close()
    garbage = os.path.join(tmp, "garbage.bt")
    with open(garbage, "wb") as f:
        f.write(b"# Octomap OcTree binary file\nid OcTree\nsize 9\nres 0.1\ndata\n\x00\xff\x13")
    for program in ("mav_plan", "mav_fly"):
        for path in ("/nonexistent/map.bt", tmp, empty, garbage):
            runner.expect([1], [path], program, ["--map", path, "--start", "0", "-2", "1", "--goal", "1", "2", "3"])
        runner.expect([2], ["'--map' needs"], program, ["--map", garbage])
        runner.expect([2], ["same point"], program, ["--start", "1", "1", "1", "--goal", "1", "1", "1"])
    runner.expect([1], ["/nonexistent/x.csv"], "bench_mapping", ["--scans", "1", "--queries", "1", "--out",
                                                                   "/nonexistent/x.csv"])


# ---- problem files ---------------------------------------------------------------------------------------

HEAD = "[problem]\nworld = paper-boxes\n"
KEYS = {
    # key: (section, bad values)
    "robot_radius": ("problem", ["-1", "0", "25", "2.01", "1e308", "nan", "inf", "abc", ""]),
    "resolution": ("problem", ["-1", "0", "0.01", "1e308", "nan", "-inf", "abc", ""]),
    "motion_step": ("problem", ["-1", "0", "1e-9", "0.31", "1e308", "nan", "inf", "abc", ""]),
    "seed": ("problem", ["-1", "1.5", "abc", "", "18446744073709551616", "1e3"]),
    "worlds": ("problem", ["-1", "0", "100001", "4294967297", "1.5", "abc", "", "nan"]),
    "checker": ("problem", ["nope", "", "fcl fcl", ","]),
    "objective": ("problem", ["nope", ""]),
    "safety_clearance": ("problem", ["-1", "0", "5.1", "1e308", "nan", "inf", "abc", ""]),
    "clearance_weight": ("problem", ["-1", "1e7", "1e308", "nan", "inf", "abc", ""]),
    "scan_noise": ("problem", ["-1", "1", "1e308", "nan", "abc", ""]),
    "name": ("problem", [""]),
    "start.x": ("problem", ["1e308", "-1e7", "nan", "inf", "abc", ""]),
    "goal.z": ("problem", ["1e308", "nan", "-inf", "abc", ""]),
    "time_limit": ("benchmark", ["-1", "0", "3601", "1e10", "1e308", "nan", "inf", "abc", ""]),
    "mem_limit": ("benchmark", ["-1", "0", "1e7", "1e308", "nan", "abc", ""]),
    "run_count": ("benchmark", ["-1", "0", "1000001", "1.5", "abc", "", "99999999999999999999"]),
    "first_solution": ("benchmark", ["maybe", "2", ""]),
    "stage_timing": ("benchmark", ["maybe", "-1", ""]),
    "output": ("benchmark", [""]),
}
# a valid value of each key, for the duplicated-key cases
VALID = {"checker": "fcl", "objective": "length", "scan_noise": "0", "name": "x", "output": "out",
         "first_solution": "true", "stage_timing": "false", "resolution": "0.1", "motion_step": "0.05",
         "robot_radius": "0.3", "safety_clearance": "0.1", "time_limit": "0.01", "mem_limit": "100"}
PLANNER_VALUES = ["-1", "1e308", "nan", "inf", "-inf", "abc", ""]
PLANNER_PARAMETERS = {
    "adaptiverrtstar": {"range": ["10001"], "goal_bias": ["2", "1.01"], "use_lattice": ["maybe", "2"],
                        "lattice_order": ["0", "65", "1.5"], "min_radius": ["0", "0.05"],
                        "fallback_threshold": ["1001", "1.5"], "horizon": ["10001"],
                        "rewire_factor": ["0.5", "4.1"], "pre_solution_range_factor": ["0.5", "21"],
                        "neighbour_radius_factor": ["101"], "band_rejection": ["1.1"],
                        "guide_resolution": ["0", "11"], "guide_radius": ["0", "101"],
                        "guide_stall_iterations": ["100001", "1.5"], "horizon_tie_tolerance": ["11"],
                        "informed_sampling": ["maybe"], "guide": ["yes please"], "no_such": ["1"]},
    "multirrtstar": {"n": ["0", "65", "1.5", "4294967295", "4294967297"], "goal_bias": ["2"],
                     "range": ["10001"], "use_lattice": ["maybe"], "first": ["65", "1.5"],
                     "safety_clearance": ["5.1"], "clearance_step": ["0", "0.051"],
                     "share_cost_bound": ["maybe"]},
    "parallelplan": {"n": ["0", "65", "1.5"], "first": ["65"]},
    "astar": {"resolution": ["11"], "heuristic": ["manhattan", "1"]},
    "rrtstar": {"range": ["abc", "nan"]},
}
BENCH = "[benchmark]\ntime_limit = 0.01\nrun_count = 1\n"


def problem(runner, tmp, name, text, key, line, fragment=""):
    path = os.path.join(tmp, name + ".cfg")
    with open(path, "wb") as f:
        f.write(text.encode("utf-8", "surrogateescape") if isinstance(text, str) else text)
    fragments = ["%s:%d: key '%s'" % (path, line, key)] + ([fragment] if fragment else [])
    runner.expect([2], fragments, "mav_benchmark", [path])


def check_problem_files(runner, tmp):
    n = 0
    for key, (section, values) in KEYS.items():
        full = section + "." + key
        for value in values:
            n += 1
            line = "%s = %s\n" % (key, value)
            if section == "problem":
                text = HEAD + line + BENCH + "[planner]\nrrtstar =\n"
                at = 3
            else:
                text = HEAD + BENCH + line + "[planner]\nrrtstar =\n"
                at = 6 if key not in ("time_limit", "run_count") else None
            if at is None:  # a key the head already sets: duplicated, so written in its place
                body = BENCH.replace(re.search(r"^%s = .*$" % key, BENCH, re.M).group(0), line.strip())
                text = HEAD + body + "[planner]\nrrtstar =\n"
                at = 2 + body.splitlines().index(line.strip()) + 1
            problem(runner, tmp, "key%d" % n, text, full, at)
        # duplicated
        n += 1
        good = VALID.get(key, "1")
        dup = "%s = %s\n%s = %s\n" % (key, good, key, good)
        if section == "problem":
            problem(runner, tmp, "key%d" % n, HEAD + dup + BENCH + "[planner]\nrrtstar =\n", full, 4, "duplicate")
        else:
            problem(runner, tmp, "key%d" % n, HEAD + BENCH + dup + "[planner]\nrrtstar =\n", full,
                    6 if key in ("time_limit", "run_count") else 7, "duplicate")
    for required, line in (("problem.world", 1), ("benchmark.time_limit", 2), ("benchmark.run_count", 2)):
        n += 1
        text = HEAD + BENCH + "[planner]\nrrtstar =\n"
        short = required.split(".")[1]
        text = re.sub(r"^%s = .*\n" % short, "", text, flags=re.M)
        at = text.splitlines().index("[%s]" % required.split(".")[0]) + 1
        problem(runner, tmp, "missing%d" % n, text, required, at, "missing required key")
    for planner, parameters in PLANNER_PARAMETERS.items():
        for parameter, specific in parameters.items():
            for value in (PLANNER_VALUES if parameter != "no_such" else []) + specific:
                n += 1
                text = HEAD + BENCH + "[planner]\n%s =\n%s.%s = %s\n" % (planner, planner, parameter, value)
                problem(runner, tmp, "planner%d" % n, text, "planner.%s.%s" % (planner, parameter), 8)
    # whole inputs
    tail = BENCH + "[planner]\nrrtstar =\n"
    problem(runner, tmp, "goal-in-box", HEAD + "goal.x = 3.2\ngoal.y = 19.3\ngoal.z = 0.8\n" + tail,
            "problem.goal", 3, "in collision")
    problem(runner, tmp, "start-is-goal", HEAD + "start.x = 5\nstart.y = 5\nstart.z = 5\ngoal.x = 5\n"
            "goal.y = 5\ngoal.z = 5\n" + tail, "problem.goal", 6, "coincides")
    problem(runner, tmp, "outside", "[problem]\nworld = forest\ngoal.x = 30\ngoal.y = 0\ngoal.z = 1\n" + tail,
            "problem.goal", 3, "outside")
    problem(runner, tmp, "radius-hang", HEAD + "robot_radius = 25\n" + tail, "problem.robot_radius", 3)
    problem(runner, tmp, "step-hang", HEAD + "motion_step = 1e-9\n" + tail, "problem.motion_step", 3)
    problem(runner, tmp, "n-hang", HEAD + BENCH + "[planner]\nmultirrtstar =\nmultirrtstar.n = -1\n",
            "planner.multirrtstar.n", 8)
    problem(runner, tmp, "bom-bad", b"\xef\xbb\xbf" + (HEAD + "robot_radius = 9\n" + tail).encode(),
            "problem.robot_radius", 3)
    problem(runner, tmp, "spaced-bad", "[ problem ]\nworld = paper-boxes\nworlds = 0\n" + tail,
            "problem.worlds", 3)
    problem(runner, tmp, "latin1", HEAD.encode() + b"name = caf\xe9\nrobot_radius = -1\n" + tail.encode(),
            "problem.robot_radius", 4)
    problem(runner, tmp, "crlf", (HEAD + "resolution = 0\n" + tail).replace("\n", "\r\n"), "problem.resolution", 3)
    problem(runner, tmp, "long-line", HEAD + "name = " + "x" * 1000000 + "\nrobot_radius = 0\n" + tail,
            "problem.robot_radius", 4)
    problem(runner, tmp, "unknown", HEAD + "robot_radious = 0.3\n" + tail, "problem.robot_radious", 3, "unknown key")
    for path in ("/nonexistent/p.cfg", tmp):
        runner.expect([2], [path], "mav_benchmark", [path])


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    runner = Runner(sys.argv[1], "--verbose" in sys.argv)
    with tempfile.TemporaryDirectory(prefix="hostile_") as tmp:
        runner.cwd = tmp
        check_command_lines(runner)
        cli = runner.cases
        check_files(runner, tmp)
        files = runner.cases - cli
        check_problem_files(runner, tmp)
        problems = runner.cases - cli - files
        runner.finish()
    print("hostile inputs: %d cases (%d command lines, %d input files, %d problem files), %d failed"
          % (runner.cases, cli, files, problems, len(runner.failures)))
    return 1 if runner.failures else 0


if __name__ == "__main__":
    sys.exit(main())
