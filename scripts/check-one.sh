#!/usr/bin/env bash
# Syntax- and warning-checks one source file with the library's compile flags, without building the
# library: lets several people work on src/ at once without breaking each other's builds.
#   scripts/check-one.sh path/to/file.cpp [build-dir]
set -euo pipefail
file=$(realpath "$1")
build=${2:-build}
cmd=$(python3 -c '
import json, sys
for e in json.load(open(sys.argv[1])):
    if "/src/" in e["file"]:
        print(e["command"]); break' "$build/compile_commands.json")
base=${cmd% -c *}
base=${base% -o *}
cd "$build"
eval "$base -fsyntax-only -x c++ \"$file\""
