#!/usr/bin/env bash
# Formatting and static checks with the committed .clang-format and .clang-tidy.
#   deploy/lint.sh            check formatting of every C++ file (no changes)
#   deploy/lint.sh --fix      reformat in place
#   deploy/lint.sh --tidy F.. run clang-tidy on the named files (needs build/compile_commands.json)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
mapfile -t files < <(git ls-files '*.cpp' '*.h')
case "${1:-}" in
  --fix) clang-format -i "${files[@]}" ;;
  --tidy) shift; clang-tidy -p build "$@" ;;
  *) clang-format --dry-run --Werror "${files[@]}" && echo "formatting: clean (${#files[@]} files)" ;;
esac
