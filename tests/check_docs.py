#!/usr/bin/env python3
"""Docs.ReferencesExist: README.md and docs/*.md name only things that exist.

Fails (exit 1, one line per problem, FILE:LINE: message) when
- a repository path they name (docs/..., demos/..., scripts/..., include/..., src/..., tests/..., cmake/...,
  images) does not exist; `{a,b}` alternatives and `*` patterns must each match something;
- `build/demos/NAME` or `build/tests/test_NAME` names a program without its source demos/NAME.cpp or
  tests/NAME.cpp;
- `#include <ompl_mav/...>` names a header that is not in include/;
- a relative Markdown link or image is broken;
- README.md is longer than 160 lines;
- a document mentions DESIGN.md or BENCHMARKS.md (files that are not in the repository).

Usage: check_docs.py [REPOSITORY_ROOT]   (default: the parent of this script's folder)
"""

import glob
import os
import re
import sys

README_MAX_LINES = 160

PATH_PREFIXES = ("docs", "demos", "scripts", "include", "src", "tests", "cmake")
# A path token: one of the prefixes, then path characters (braces and * for alternatives and patterns).
PATH_RE = re.compile(
    r"(?<![\w./-])(?:\.\./)?((?:%s)/[\w./*{},+-]*)" % "|".join(PATH_PREFIXES))
PROGRAM_RE = re.compile(r"(?<![\w./-])build/(demos|tests)/([\w-]+)")
INCLUDE_RE = re.compile(r"#include\s*<(ompl_mav/[\w./-]+)>")
LINK_RE = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
FORBIDDEN_RE = re.compile(r"\b(DESIGN|BENCHMARKS)\.md\b")


def expand_braces(pattern):
    """`a{b,c}d` -> [abd, acd], recursively."""
    match = re.search(r"\{([^{}]*)\}", pattern)
    if not match:
        return [pattern]
    out = []
    for alternative in match.group(1).split(","):
        out.extend(expand_braces(pattern[: match.start()] + alternative + pattern[match.end():]))
    return out


def exists(root, path):
    full = os.path.join(root, path)
    if "*" in path:
        return bool(glob.glob(full))
    return os.path.exists(full)


def clean(token):
    """Strips what ends a sentence or a code span rather than the path."""
    token = token.rstrip(".,:;)")
    if token.count("{") != token.count("}"):
        token = token.split("{")[0]
    return token


def check_file(root, rel, problems):
    text = open(os.path.join(root, rel), encoding="utf-8").read()
    lines = text.split("\n")
    if rel == "README.md" and len(lines) - (1 if text.endswith("\n") else 0) > README_MAX_LINES:
        problems.append("%s: %d lines, at most %d" % (rel, len(lines) - 1, README_MAX_LINES))
    folder = os.path.dirname(rel)
    for number, line in enumerate(lines, 1):
        where = "%s:%d" % (rel, number)
        if FORBIDDEN_RE.search(line):
            problems.append("%s: mentions %s, which is not in the repository" %
                            (where, FORBIDDEN_RE.search(line).group(0)))
        for match in LINK_RE.finditer(line):
            target = match.group(1)
            if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
                continue  # a URL or an anchor in the same document
            path = os.path.normpath(os.path.join(folder, target.split("#")[0]))
            if not exists(root, path):
                problems.append("%s: broken link %s (%s does not exist)" % (where, target, path))
        for match in PATH_RE.finditer(line):
            token = clean(match.group(1))
            if token.rstrip("/") in PATH_PREFIXES:
                continue
            for path in expand_braces(token):
                if not exists(root, path.rstrip("/")):
                    problems.append("%s: %s does not exist" % (where, path))
        for match in PROGRAM_RE.finditer(line):
            kind, name = match.groups()
            source = "demos/%s.cpp" % name if kind == "demos" else "tests/%s.cpp" % name[len("test_"):]
            if kind == "tests" and not name.startswith("test_"):
                problems.append("%s: build/tests/%s is not a test program (test_NAME)" % (where, name))
            elif not exists(root, source):
                problems.append("%s: build/%s/%s has no source %s" % (where, kind, name, source))
        for match in INCLUDE_RE.finditer(line):
            header = "include/" + match.group(1)
            if not exists(root, header):
                problems.append("%s: %s does not exist" % (where, header))


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    documents = ["README.md"] + sorted(
        os.path.relpath(p, root) for p in glob.glob(os.path.join(root, "docs", "*.md")))
    problems = []
    for rel in documents:
        if os.path.exists(os.path.join(root, rel)):
            check_file(root, rel, problems)
        else:
            problems.append("%s: missing" % rel)
    for problem in problems:
        print(problem)
    print("%d documents, %d problems" % (len(documents), len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
