#!/usr/bin/env bash
# tools/cross/compare_eval.awk, the per-frame comparison of tools/cross-check.sh: passes
# the same rows and a last-digit rounding step, fails a changed flag or actor frame, a
# larger difference and a missing row. Usage: compare_eval_test.sh SOURCE_ROOT
set -euo pipefail
compare=$1/tools/cross/compare_eval.awk
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/a.csv" <<'CSV'
frame,motion,primitive,actor_frame,estimate,score,flags,true_motion,true_actor_frame,pose_error_mm
0,kick,0,0,-21.572,0.0000,33,kick,0.000,0.0
1,kick,0,1,-21.207,0.0000,33,kick,1.000,0.0
2,kick,1,14,110.250,3.1250,1,kick,14.000,12.5
3,,,,,,8,kick,15.000,
CSV
failures=0
expect() {  # expect PASS|FAIL WHAT SED-EXPRESSION
  sed "$3" "$work/a.csv" >"$work/b.csv"
  if awk -F, -f "$compare" "$work/a.csv" "$work/b.csv" >"$work/out" 2>&1; then got=PASS; else got=FAIL; fi
  if [ "$got" = "$1" ]; then
    echo "ok: $2: $got ($(tail -1 "$work/out"))"
  else
    echo "WRONG: $2: $got, expected $1"; cat "$work/out"
    failures=$((failures + 1))
  fi
}
expect PASS "the same rows" 's/x/x/'
expect PASS "an estimate one step of its last digit off" '4s/110.250/110.251/'
expect PASS "a pose error one step of its last digit off" '4s/,12.5$/,12.4/'
expect FAIL "an estimate two steps off" '4s/110.250/110.252/'
expect FAIL "a changed flag" '2s/,33,/,1,/'
expect FAIL "a changed actor frame" '4s/,1,14,/,1,15,/'
expect FAIL "a value where none was" '5s/^3,,,,/3,kick,0,2,/'
expect FAIL "a missing row" '$d'
expect FAIL "an extra row" '$p'
expect FAIL "another header" '1s/estimate/estimate_mm/'
[ $failures -eq 0 ] || { echo "$failures cases wrong"; exit 1; }
echo "compare_eval.awk: every case as expected"
