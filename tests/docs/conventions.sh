#!/usr/bin/env bash
# Conventions of the tree that no compiler checks (tests/docs/CMakeLists.txt):
#  - README.md is under 200 lines: what kata is, the two commands, the tour, where next;
#  - no tracker numbers anywhere ("issue N", "acceptance N"): the tree says what is
#    true, the tracker keeps its own history.
set -uo pipefail
root="$1"
cd "$root"
status=0
lines=$(wc -l < README.md)
if [ "$lines" -ge 200 ]; then
  echo "conventions: README.md has $lines lines (under 200: move reference to docs/)" >&2
  status=1
fi
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  files=$(git ls-files --cached --others --exclude-standard | grep -v '^tests/fuzz/corpus/')
else
  files=$(find . -path ./build -prune -o -path ./.git -prune -o -type f -print | sed 's|^\./||' |
          grep -v '^tests/fuzz/corpus/')
fi
pattern='\b(issue|issues|acceptance|task)s?[ #]+[0-9]+'
hits=$(printf '%s\n' "$files" | while read -r f; do
  [ -f "$f" ] && grep -nIiEH "$pattern" "$f"
done)
if [ -n "$hits" ]; then
  echo "conventions: tracker numbers in the tree (say what is true instead):" >&2
  printf '%s\n' "$hits" >&2
  status=1
fi
[ $status -eq 0 ] && echo "conventions: README $lines lines, no tracker numbers"
exit $status
