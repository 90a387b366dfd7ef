#!/usr/bin/env bash
# The Debian package (cmake/ompl_mavPackaging.cmake): builds it with `cpack -G DEB`, checks its control
# fields (name, version, the Debian packages of the libraries mav_benchmark links), extracts it with
# `dpkg -x` into a clean folder and runs the extracted mav_benchmark on the two shards of a tiny problem
# file, merges their logs with the extracted merge script, and configures a project that finds the
# extracted CMake config by version. With --install it also installs the package with apt-get (dpkg -i
# and its dependencies), runs the installed mav_benchmark and removes the package again (CI on a
# throw-away machine, as root).
#   tests/package_check.sh BUILD_DIR [VERSION] [--install]      (VERSION "" or none: the build's)
set -euo pipefail
tests=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:?usage: package_check.sh BUILD_DIR [VERSION] [--install]}" && pwd)
version=${2:-}
# No VERSION: the project()'s, from the build's cache.
[ -n "$version" ] || version=$(sed -n 's/^CMAKE_PROJECT_VERSION:[A-Z]*=//p' "$build/CMakeCache.txt")
install=${3:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() {
  echo "FAIL: $*" >&2
  exit 1
}

cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/pkg" >"$tmp/cpack.log" 2>&1 ||
  { cat "$tmp/cpack.log"; fail "cpack -G DEB"; }
deb=$(ls "$tmp"/pkg/ompl-mav_"$version"-*_*.deb 2>/dev/null | head -1)
[ -n "$deb" ] || fail "no ompl-mav_$version-*.deb in $(ls "$tmp/pkg")"
echo "built $(basename "$deb") ($(du -k "$deb" | cut -f1) kB)"

# Control fields: the version, and a dependency on the package of every library mav_benchmark links.
info=$(dpkg-deb -I "$deb")
grep -q "^ Package: ompl-mav$" <<<"$info" || fail "Package field: $info"
grep -q "^ Version: $version-" <<<"$info" || fail "Version field is not $version-*: $info"
depends=$(sed -n 's/^ Depends: //p' <<<"$info")
[ -n "$depends" ] || fail "no Depends field: $info"
for lib in libompl.so libfcl.so liboctomap.so libboost_program_options.so libstdc++.so; do
  path=$(ldd "$build/demos/mav_benchmark" | awk -v l="$lib" 'index($1, l) == 1 {print $3; exit}')
  [ -n "$path" ] || fail "mav_benchmark does not link $lib"
  owner=$(dpkg -S "$(readlink -f "$path")" | head -1 | cut -d: -f1)
  [[ ", $depends," == *", $owner "* || ", $depends," == *", $owner,"* ]] ||
    fail "Depends lacks $owner (of $lib): $depends"
done
echo "Depends: $depends"

# Contents: executables, library, headers, CMake config and its version file, campaign scripts.
contents=$(dpkg-deb -c "$deb" | awk '{print $6}')
for f in ./usr/bin/mav_benchmark ./usr/bin/bench_flight ./usr/lib/libompl_mav.a \
         ./usr/include/ompl_mav/benchmark/BenchmarkConfig.h ./usr/lib/cmake/ompl_mav/ompl_mavConfig.cmake \
         ./usr/lib/cmake/ompl_mav/ompl_mavConfigVersion.cmake ./usr/share/ompl_mav/slurm_benchmark.sh \
         ./usr/share/ompl_mav/parallel_benchmark.sh ./usr/share/ompl_mav/merge_benchmark.py \
         ./usr/share/ompl_mav/problems/smoke.cfg; do
  grep -qx -- "$f" <<<"$contents" || fail "the package lacks $f"
done

# A clean folder: the extracted mav_benchmark runs a tiny problem file and its log merges.
dpkg -x "$deb" "$tmp/root"
root=$tmp/root/usr
! ldd "$root/bin/mav_benchmark" | grep "not found" || fail "unresolved libraries"
! ldd "$root/bin/mav_benchmark" | grep -q "$build" || fail "mav_benchmark links the build tree"
mkdir "$tmp/run"
cp "$tests/campaign/tiny.cfg" "$tmp/run/tiny.cfg"
run_tiny() { # BIN_DIR SHARE_DIR: shards 0/2 and 1/2, merged
  rm -rf "$tmp/run/out"
  for k in 0 1; do
    LD_LIBRARY_PATH="$root/lib" "$1/mav_benchmark" --shard "$k/2" "$tmp/run/tiny.cfg" >"$tmp/run.log" 2>&1 ||
      { cat "$tmp/run.log"; fail "$1/mav_benchmark --shard $k/2 tiny.cfg"; }
  done
  python3 "$2/merge_benchmark.py" "$tmp/run/out" 2 >"$tmp/merge.log" 2>&1 ||
    { cat "$tmp/merge.log"; fail "$2/merge_benchmark.py out 2"; }
  db=$tmp/run/out/tiny.db
  runs=$(sqlite3 "$db" "SELECT COUNT(*) FROM runs")
  [ "$runs" = 8 ] || fail "$db has $runs runs, expected 8 (2 worlds x 2 planners x 2 runs)"
  grep -q "$version" "$tmp"/run/out/*.shard-0-of-2.log || fail "the logs do not carry the version $version"
}
run_tiny "$root/bin" "$root/share/ompl_mav"
# The extracted Slurm driver finds its helpers and the extracted merge script.
share=$root/share/ompl_mav
dry=$(bash "$share/slurm_benchmark.sh" --submit 2 --bin "$root/bin" --dry-run "$tmp/run/tiny.cfg") ||
  fail "the extracted slurm_benchmark.sh --dry-run: $dry"
[[ "$dry" == *"$share/merge_benchmark.py"* ]] || fail "the extracted driver's merge: $dry"
echo "extracted mav_benchmark: shards 0/2 and 1/2, 8 runs merged into $(basename "$db")"

# find_package(ompl_mav VERSION) against the extracted config: 0.x (same minor) found, 99 refused.
mkdir "$tmp/consumer"
cat >"$tmp/consumer/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.16)
project(version_check LANGUAGES CXX)
find_package(ompl_mav ${WANT} REQUIRED)
message(STATUS "ompl_mav_VERSION=${ompl_mav_VERSION}")
EOF
out=$(cmake -S "$tmp/consumer" -B "$tmp/consumer/b1" -DWANT="$version" -DCMAKE_PREFIX_PATH="$root" 2>&1) ||
  { echo "$out"; fail "find_package(ompl_mav $version) in the extracted package"; }
grep -q "ompl_mav_VERSION=$version" <<<"$out" || fail "ompl_mav_VERSION is not $version: $out"
! cmake -S "$tmp/consumer" -B "$tmp/consumer/b2" -DWANT=99.0 -DCMAKE_PREFIX_PATH="$root" >/dev/null 2>&1 ||
  fail "find_package(ompl_mav 99.0) accepted version $version"
echo "find_package(ompl_mav $version): found; 99.0: refused"

if [ "$install" = --install ]; then
  ! dpkg-query -W ompl-mav >/dev/null 2>&1 || fail "ompl-mav is installed already: not touching it"
  trap 'dpkg -r ompl-mav >/dev/null 2>&1 || true; rm -rf "$tmp"' EXIT
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$deb" >"$tmp/apt.log" 2>&1 ||
    { cat "$tmp/apt.log"; fail "apt-get install $deb"; }
  [ "$(dpkg-query -W -f='${Version}' ompl-mav)" = "$(sed -n 's/^ Version: //p' <<<"$info")" ] ||
    fail "installed version differs"
  root=/usr
  run_tiny /usr/bin /usr/share/ompl_mav
  dpkg -r ompl-mav >/dev/null
  [ ! -e /usr/bin/mav_benchmark ] || fail "dpkg -r left /usr/bin/mav_benchmark"
  echo "installed with apt-get, ran /usr/bin/mav_benchmark, removed"
fi
echo "package check passed"
