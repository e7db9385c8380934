#!/usr/bin/env bash
# Formats every C++ source of the tree by .clang-format (clang-format 14, as the test
# `format` checks); with --check, only says which files differ (exit 1 when any does).
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=${CLANG_FORMAT:-clang-format}
if ! version=$("$clang_format" --version 2>/dev/null); then
  echo "format: $clang_format not found (tools/setup-debian.sh installs clang-format)" >&2
  exit 1
fi
case "$version" in
  *"version 14."*) ;;
  *) echo "format: .clang-format is kept with clang-format 14; this is: $version (set CLANG_FORMAT)" >&2
     exit 1 ;;
esac
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' 2>/dev/null ||
                     find engine hal platform tools tests -name '*.cpp' -o -name '*.hpp')
if [ "${1:-}" = "--check" ]; then
  "$clang_format" --dry-run --Werror "${files[@]}"
  echo "format: ${#files[@]} files as .clang-format says"
else
  "$clang_format" -i "${files[@]}"
fi
