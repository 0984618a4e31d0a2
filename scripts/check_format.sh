#!/usr/bin/env bash
# The C++ tree against .clang-format with Debian's clang-format-14: lists every file that differs
# and exits 1 when one does. --fix rewrites them instead.
#   scripts/check_format.sh [--fix]
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
formatter=clang-format-14
command -v "$formatter" > /dev/null || { echo "check_format: $formatter is not installed" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.h')
if [ "${1:-}" = --fix ]; then
  "$formatter" -i "${files[@]}"
  exit 0
fi
unformatted=()
for f in "${files[@]}"; do
  "$formatter" --dry-run --Werror "$f" > /dev/null 2>&1 || unformatted+=("$f")
done
if [ ${#unformatted[@]} -gt 0 ]; then
  echo "check_format: ${#unformatted[@]} file(s) differ from .clang-format (scripts/check_format.sh --fix):"
  printf '  %s\n' "${unformatted[@]}"
  exit 1
fi
echo "check_format: ${#files[@]} files match .clang-format"
