#!/usr/bin/env bash
# Formats every C and C++ file git tracks with the tree's .clang-format (clang-format from
# scripts/setup.sh). `--check` changes nothing and fails, listing the files, when any would change.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
mapfile -t files < <(git ls-files '*.c' '*.h' '*.cpp' '*.hpp')
if [ "${1:-}" = --check ]; then
  clang-format --dry-run -Werror "${files[@]}"
  echo "format: ${#files[@]} files as .clang-format says"
else
  clang-format -i "${files[@]}"
  echo "format: ${#files[@]} files formatted"
fi
