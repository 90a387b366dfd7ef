#!/usr/bin/env bash
# Fails when any tracked C++ file is not formatted as the repository's .clang-format says (Debian's
# clang-format 14, installed when missing). Lists the files that need `clang-format-14 -i`.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v clang-format-14 >/dev/null; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends clang-format-14
fi

bad=()
while IFS= read -r -d '' f; do
  clang-format-14 --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done < <(git ls-files -z '*.cpp' '*.h' '*.hpp')
if [ ${#bad[@]} -gt 0 ]; then
  echo "not formatted (run clang-format-14 -i on them):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "formatting: $(git ls-files '*.cpp' '*.h' '*.hpp' | wc -l) files clean"
