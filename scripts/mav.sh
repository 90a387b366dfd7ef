#!/usr/bin/env bash
# One entry point for a fresh Debian bookworm machine: installs the Debian packages ompl_mav needs
# (only those missing), configures and builds, then runs the main demo or the test suite.
#   scripts/mav.sh demo [demo options]   build and run mav_plan
#   scripts/mav.sh test [ctest options]  build and run every test through ctest
#   scripts/mav.sh fuzz [SECONDS] [TARGET...]  also install clang-14 and its libFuzzer runtime, then build
#                                        and run the fuzz targets (scripts/fuzz.sh, docs/fuzzing.md)
# Environment: BUILD_DIR (default build), CMAKE_ARGS (extra configure arguments), JOBS, BUILD_TARGETS
# (build only these targets instead of everything).
set -euo pipefail
cd "$(dirname "$0")/.."

mode=${1:-}
[ $# -gt 0 ] && shift
case "$mode" in
  demo|test|build|fuzz) ;;
  *) echo "usage: $0 demo|test|build|fuzz [options]" >&2; exit 2 ;;
esac

packages=(cmake make g++ pkg-config libompl-dev libfcl-dev libccd-dev liboctomap-dev libdynamicedt3d-dev
          libeigen3-dev libboost-dev libboost-program-options-dev libboost-serialization-dev
          libboost-filesystem-dev libboost-system-dev libgtest-dev libgmock-dev libbenchmark-dev
          ompl-demos python3-matplotlib sqlite3 doxygen
          dpkg-dev parallel
          python3-dev python3-numpy python3-pytest pybind11-dev)
# The fuzz targets only: clang with its libFuzzer and sanitizer runtimes.
[ "$mode" = fuzz ] && packages+=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  echo "installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

[ "$mode" = fuzz ] && exec bash scripts/fuzz.sh "$@"

build=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}
# shellcheck disable=SC2086
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-}
# shellcheck disable=SC2086
cmake --build "$build" -j "$jobs" ${BUILD_TARGETS:+--target $BUILD_TARGETS}

case "$mode" in
  demo) "$build/demos/mav_plan" "$@" ;;
  test) ctest --test-dir "$build" --output-on-failure -j "$jobs" "$@" ;;
  build) ;;
esac
