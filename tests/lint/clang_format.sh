#!/usr/bin/env bash
# Every C++ file of the repository is formatted by the root .clang-format: clang-format
# --dry-run -Werror names each line that is not. Usage: clang_format.sh SOURCE_DIR
# Tracked files only (git ls-files), so a build folder's generated code is not checked; a source
# tree without .git (the container's) has nothing to check here and skips (77).
set -euo pipefail
cd "$1"
command -v clang-format > /dev/null || { echo "clang-format is missing (scripts/setup installs it)"; exit 1; }
git rev-parse --git-dir > /dev/null 2>&1 || { echo "not a git checkout: skipped"; exit 77; }
mapfile -t files < <(git ls-files '*.cpp' '*.h')
[ ${#files[@]} -gt 100 ] || { echo "FAIL: only ${#files[@]} C++ files found"; exit 1; }
report=$(mktemp)
trap 'rm -f "$report"' EXIT
if ! clang-format --dry-run -Werror "${files[@]}" 2> "$report"; then
  grep 'error:' "$report" | head -20
  echo "FAIL: $(grep -c 'error:' "$report") lines are not clang-formatted (clang-format -i FILE)"
  exit 1
fi
echo "clang_format: ${#files[@]} files ok"
