#!/usr/bin/env bash
# Fails, listing the files, when any tracked C++ source differs from what clang-format makes of
# it (.clang-format). To fix: clang-format -i $(git ls-files '*.cpp' '*.hpp').
# One clang-format process checks every file (one per file took 27 s of CI for 351 files); its
# diagnostics name the files that differ.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
if ! report=$(clang-format --dry-run --Werror "${files[@]}" 2>&1); then
  mapfile -t bad < <(grep -oE '^[^:]+\.(cpp|hpp):[0-9]+:[0-9]+: (error|warning)' <<< "$report" | cut -d: -f1 | sort -u)
  if [ ${#bad[@]} -eq 0 ]; then
    echo "check_format: clang-format failed:" >&2
    echo "$report" >&2
    exit 1
  fi
  echo "check_format: ${#bad[@]} file(s) not formatted as .clang-format says:" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files formatted"
