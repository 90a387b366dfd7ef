#!/usr/bin/python3
"""Merges the OMPL logs of the N shards of one problem file (mav_benchmark --shard K/N) into one Planner
Arena database.

    scripts/merge_benchmark.py OUTPUT N [--name NAME] [--db FILE] [--plots DIR] [--statistics PROGRAM]

OUTPUT is the problem file's output directory; it holds NAME.shards-of-N.tsv (the split, written by every
shard; the same text as `mav_benchmark --list-shards N`) and the shards' logs EXPERIMENT.shard-K-of-N.log
(EXPERIMENT.log when N is 1). Every shard's logs must exist and be complete: a log is complete when it is a
whole OMPL log (every planner block, every run row, the closing "." line) holding exactly the runs the split
gives it (planner, run index, run seed). Otherwise nothing is merged: each shard with a missing or
incomplete log is named with its experiments, and the exit status is 1, so that shard can be rerun alone.

Merging: the shards' runs of each experiment become one log OUTPUT/merged-of-N/EXPERIMENT.log, planners in
the problem file's order and runs in run-index order (the log the whole run writes, but for its host, start
time and total time: the hosts joined by commas, the earliest start, the sum), every run once. Those logs
are loaded with ompl_benchmark_statistics into a new database (default OUTPUT/NAME.db), written under a
temporary name and renamed, so rerunning the merge replaces it rather than adding the runs twice. --plots
DIR draws scripts/plot_benchmark.py's plots of it into DIR.

Exit status: 0 merged, 1 a shard is missing or incomplete (or a tool failed), 2 a bad command line.
"""

import argparse
import glob
import os
import shutil
import subprocess
import sys


class Log:
    """An OMPL benchmark log: its header lines (up to "N planners") and its planner blocks."""

    def __init__(self, path):
        self.path = path
        self.header = []
        self.planners = []  # [(name, common lines, run property names, rows, progress names, progress rows)]
        with open(path) as f:
            lines = f.read().split("\n")
        self._parse(lines)

    def _parse(self, lines):
        i = 0
        count = None
        while i < len(lines):
            line = lines[i]
            if line == "<<<|":
                j = i + 1
                while j < len(lines) and not lines[j].startswith("|>>>"):
                    j += 1
                self.header.extend(lines[i:j + 1])
                i = j + 1
                continue
            if line.endswith(" planners") and line.split()[0].isdigit():
                count = int(line.split()[0])
                i += 1
                break
            self.header.append(line)
            i += 1
        if count is None:
            raise ValueError("no planner count")
        for _ in range(count):
            i = self._planner(lines, i)
        if any(line.strip() for line in lines[i:]):
            raise ValueError("text after the last planner")

    def _planner(self, lines, i):
        def count_of(line, words):
            head, _, tail = line.partition(" ")
            if tail != words or not head.isdigit():
                raise ValueError("expected '%s' at line %d" % (words, i + 1))
            return int(head)

        name = lines[i]
        n = count_of(lines[i + 1], "common properties")
        common = lines[i + 2:i + 2 + n]
        i += 2 + n
        n = count_of(lines[i], "properties for each run")
        names = lines[i + 1:i + 1 + n]
        i += 1 + n
        runs = count_of(lines[i], "runs")
        rows = []
        for line in lines[i + 1:i + 1 + runs]:
            values = line.split("; ")[:-1]
            if len(values) != len(names) or not line.endswith("; "):
                raise ValueError("a run row of %s has %d values for %d properties" % (name, len(values),
                                                                                        len(names)))
            rows.append(dict(zip(names, values)))
        i += 1 + runs
        progress_names, progress_rows = [], []
        if lines[i].endswith(" progress properties for each run"):
            n = count_of(lines[i], "progress properties for each run")
            progress_names = lines[i + 1:i + 1 + n]
            i += 1 + n
            runs = count_of(lines[i], "runs")
            progress_rows = lines[i + 1:i + 1 + runs]
            i += 1 + runs
        if i >= len(lines) or lines[i] != ".":
            raise ValueError("planner block %s does not end with '.'" % name)
        if len(rows) != (len(progress_rows) if progress_names else len(rows)):
            raise ValueError("planner block %s has %d runs but %d progress rows" % (name, len(rows),
                                                                                   len(progress_rows)))
        self.planners.append((name, common, names, rows, progress_names, progress_rows))
        return i + 1

    def runs(self):
        """(planner, run index, run seed) of every run."""
        out = []
        for name, _, _, rows, _, _ in self.planners:
            for row in rows:
                out.append((name, int(row.get("run index INTEGER", -1)), int(row.get("run seed INTEGER", -1))))
        return out


def read_plan(path):
    """The split: {shard: {experiment: sorted [(planner, run, seed)]}} and the experiments in order."""
    plan, experiments = {}, []
    with open(path) as f:
        header = f.readline().rstrip("\n").split("\t")
        if header[:7] != ["shard", "experiment", "world_seed", "checker", "planner", "run", "run_seed"]:
            raise ValueError("%s is not a shard plan" % path)
        for line in f:
            shard, experiment, _, _, planner, run, seed = line.rstrip("\n").split("\t")[:7]
            plan.setdefault(int(shard), {}).setdefault(experiment, []).append(
                ("geometric_" + planner, int(run), int(seed)))
            if experiment not in experiments:
                experiments.append(experiment)
    return plan, experiments


def log_name(directory, experiment, shard, count):
    name = experiment + (".log" if count == 1 else ".shard-%d-of-%d.log" % (shard, count))
    return os.path.join(directory, name)


def check_shards(directory, plan, count):
    """The logs by experiment ([(shard, Log)]) and the problems by shard ({shard: [text]})."""
    logs, problems = {}, {}
    for shard in range(count):
        for experiment, expected in plan.get(shard, {}).items():
            path = log_name(directory, experiment, shard, count)
            if not os.path.exists(path):
                problems.setdefault(shard, []).append("%s (no log %s)" % (experiment, path))
                continue
            try:
                log = Log(path)
            except (ValueError, IndexError, OSError) as error:
                problems.setdefault(shard, []).append("%s (incomplete log %s: %s)" % (experiment, path, error))
                continue
            if sorted(log.runs()) != sorted(expected):
                problems.setdefault(shard, []).append(
                    "%s (log %s holds %d runs, the split gives it %d other or more)" %
                    (experiment, path, len(log.runs()), len(expected)))
                continue
            logs.setdefault(experiment, []).append((shard, log))
    return logs, problems


def header_value(header, prefix):
    return next((line for line in header if line.startswith(prefix)), None)


def planner_specs(header):
    """The setup text's "Planner NAME specs:" paragraphs (after "Properties of benchmarked planners:")."""
    if "Properties of benchmarked planners:" not in header:
        return 0, 0, {}
    begin = header.index("Properties of benchmarked planners:") + 1
    end = header.index("|>>>", begin)
    specs, name = {}, None
    for line in header[begin:end]:
        if line.startswith("Planner ") and line.endswith(" specs:"):
            name = line
        if name:
            specs.setdefault(name, []).append(line)
    return begin, end, specs


def merged_header(logs):
    """The first shard's header with the hosts, earliest start and total time of all of them, and every
    shard's planners in its setup text."""
    header = list(logs[0].header)
    begin, end, specs = planner_specs(header)
    for log in logs[1:]:
        for name, lines in planner_specs(log.header)[2].items():
            specs.setdefault(name, lines)
    if specs:
        header[begin:end] = [line for lines in specs.values() for line in lines]
    hosts = []
    for log in logs:
        host = header_value(log.header, "Running on ").split()[-1]
        if host not in hosts:
            hosts.append(host)
    starts = sorted(header_value(log.header, "Starting at ")[len("Starting at "):] for log in logs)
    total = sum(float(next(line for line in log.header
                           if line.endswith(" seconds spent to collect the data")).split()[0]) for log in logs)
    for k, line in enumerate(header):
        if line.startswith("Running on "):
            header[k] = "Running on " + ",".join(hosts)
        elif line.startswith("Starting at "):
            header[k] = "Starting at " + starts[0]
        elif line.endswith(" seconds spent to collect the data"):
            header[k] = "%s seconds spent to collect the data" % repr(total)
    return header


def merged_planner(blocks):
    """One planner block from that planner's blocks in several logs, runs in run-index order."""
    name, common = blocks[0][0], blocks[0][1]
    names = sorted(set(n for block in blocks for n in block[2]))
    progress_names = sorted(set(n for block in blocks for n in block[4]))
    runs = []
    for _, _, _, rows, pnames, prows in blocks:
        for r, row in enumerate(rows):
            progress = ""
            if progress_names:
                samples = []
                for sample in (prows[r].split(";")[:-1] if pnames else []):
                    values = dict(zip(pnames, sample.split(",")[:-1]))
                    samples.append("".join(values.get(n, "") + "," for n in progress_names) + ";")
                progress = "".join(samples)
            runs.append((int(row["run index INTEGER"]), row, progress))
    runs.sort(key=lambda run: run[0])
    out = [name, "%d common properties" % len(common)] + common
    out += ["%d properties for each run" % len(names)] + names + ["%d runs" % len(runs)]
    out += ["".join(row.get(n, "") + "; " for n in names) for _, row, _ in runs]
    if progress_names:
        out += ["%d progress properties for each run" % len(progress_names)] + progress_names
        out += ["%d runs" % len(runs)] + [progress for _, _, progress in runs]
    return out + ["."]


def merge_experiment(logs):
    """The text of one log from the logs of one experiment (in shard order)."""
    order, blocks = [], {}
    for log in logs:
        for block in log.planners:
            if block[0] not in blocks:
                order.append(block[0])
            blocks.setdefault(block[0], []).append(block)
    lines = merged_header(logs) + ["%d planners" % len(order)]
    for name in order:
        lines += merged_planner(blocks[name])
    return "\n".join(lines) + "\n"


def find_plan(directory, count, name):
    if name:
        return os.path.join(directory, "%s.shards-of-%d.tsv" % (name, count))
    plans = sorted(glob.glob(os.path.join(directory, "*.shards-of-%d.tsv" % count)))
    if len(plans) > 1:
        sys.exit("merge_benchmark: %s holds the splits of several problem files (%s): say which with --name" %
                 (directory, ", ".join(os.path.basename(p) for p in plans)))
    return plans[0] if plans else os.path.join(directory, "NAME.shards-of-%d.tsv" % count)


def find_statistics(given):
    for candidate in ([given] if given else []) + ["/usr/bin/ompl_benchmark_statistics",
                                                   "/usr/local/bin/ompl_benchmark_statistics",
                                                   "/usr/share/ompl/demos/ompl_benchmark_statistics.py"]:
        if candidate and os.path.exists(candidate):
            return candidate
    sys.stderr.write("merge_benchmark: ompl_benchmark_statistics not found (Debian package ompl-demos)\n")
    sys.exit(1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("output", help="the problem file's output directory")
    parser.add_argument("count", type=int, help="N, the number of shards")
    parser.add_argument("--name", help="the problem's name (when OUTPUT holds several splits of N)")
    parser.add_argument("--db", help="the database to write (default OUTPUT/NAME.db)")
    parser.add_argument("--plots", metavar="DIR", help="draw scripts/plot_benchmark.py's plots into DIR")
    parser.add_argument("--statistics", help="the ompl_benchmark_statistics program")
    parser.add_argument("--check", action="store_true", help="check the shards only; merge nothing")
    args = parser.parse_args()
    if args.count < 1:
        parser.error("N must be at least 1, got %d" % args.count)

    plan_path = find_plan(args.output, args.count, args.name)
    if not os.path.exists(plan_path):
        print("merge_benchmark: no shard of %d has run in %s (no %s): run every shard, "
              "mav_benchmark --shard K/%d PROBLEM.cfg for K = 0..%d" %
              (args.count, args.output, os.path.basename(plan_path), args.count, args.count - 1))
        return 1
    name = os.path.basename(plan_path)[:-len(".shards-of-%d.tsv" % args.count)]
    plan, experiments = read_plan(plan_path)
    logs, problems = check_shards(args.output, plan, args.count)
    if problems:
        for shard in sorted(problems):
            print("shard %d/%d is missing %d of its %d experiment(s); rerun it with "
                  "mav_benchmark --shard %d/%d PROBLEM.cfg:" %
                  (shard, args.count, len(problems[shard]), len(plan[shard]), shard, args.count))
            for problem in problems[shard]:
                print("  " + problem)
        return 1
    runs = sum(len(units) for shard in plan.values() for units in shard.values())
    print("every shard of %d is complete: %d experiments, %d runs" % (args.count, len(experiments), runs))
    if args.check:
        return 0

    merged_dir = os.path.join(args.output, "merged-of-%d" % args.count)
    os.makedirs(merged_dir, exist_ok=True)
    merged = []
    for experiment in experiments:
        path = os.path.join(merged_dir, experiment + ".log")
        with open(path + ".tmp", "w") as f:
            f.write(merge_experiment([log for _, log in sorted(logs[experiment], key=lambda x: x[0])]))
        os.replace(path + ".tmp", path)
        merged.append(path)

    db = args.db or os.path.join(args.output, name + ".db")
    temporary = db + ".tmp"
    if os.path.exists(temporary):
        os.remove(temporary)
    result = subprocess.run([find_statistics(args.statistics)] + merged + ["-d", temporary],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        sys.stderr.write(result.stdout + "merge_benchmark: ompl_benchmark_statistics failed\n")
        return 1
    os.replace(temporary, db)
    print("wrote %s (%d merged logs in %s)" % (db, len(merged), merged_dir))
    if args.plots:
        plot = os.path.join(os.path.dirname(os.path.abspath(__file__)), "plot_benchmark.py")
        if subprocess.run([sys.executable, plot, db, "--out", args.plots]).returncode != 0:
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
