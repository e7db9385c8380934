#!/usr/bin/env bash
# kata on aarch64 (the ARM boards kiosks run on), checked against this machine's build.
# The last step of the README's test command, so CI cross-builds and compares on every
# change. See docs/cross-builds.md.
#   tools/cross-check.sh [HOST_BUILD_DIR]      default build/dev (the test command's)
# 1. Cross-builds the kata target (toolchain/aarch64-linux-gnu.cmake, build/aarch64,
#    Release, no tests). Needs `tools/setup-debian.sh --cross aarch64`.
# 2. Runs the same jobs with both binaries, the aarch64 one under qemu-aarch64:
#    kata demo; kata train of the README tour's plan on the shared recordings
#    (KATA_MOCAP_DIR, default ../shared/data/mocap); kata eval --out of person dg's
#    take 013 on those tables against its truth; and this machine's kata eval on the
#    tables aarch64 wrote (the file is the same format on every machine).
# 3. Compares (tools/cross/compare_eval.awk for the per-frame outputs) and says what
#    differs; exits 1 if anything differs beyond what docs/cross-builds.md allows:
#    the demo's generated recordings byte for byte, the printed reports line for line
#    (timings left out), every frame's motion, primitive, actor frame and flags, and
#    the per-frame estimates, scores and pose errors to their last printed digit.
set -euo pipefail
cd "$(dirname "$0")/.."

host_build=${1:-build/dev}
host_kata=$host_build/tools/kata
cross_build=build/aarch64
triple=aarch64-linux-gnu
mocap=${KATA_MOCAP_DIR:-../shared/data/mocap}
hdm05=$mocap/asfamc/hdm05_kickLFront
truth=$mocap/../truth/kick_dg013_vs_bd001.csv
plan=tests/plans/hdm05_kick_pooled_without_dg.toml

fail() {
  echo "cross-check: $*" >&2
  exit 1
}
[ -x "$host_kata" ] || fail "no kata in $host_build/tools (build it first: cmake --build --preset dev)"
command -v $triple-g++ >/dev/null || fail "no $triple-g++: run tools/setup-debian.sh --cross aarch64"
command -v qemu-aarch64 >/dev/null || fail "no qemu-aarch64: run tools/setup-debian.sh --cross aarch64"
[ -d "$hdm05" ] || fail "the shared recordings are not at $mocap (KATA_MOCAP_DIR names another folder)"
[ -f "$truth" ] || fail "no truth file at $truth"

start=$(date +%s)
cmake -S . -B $cross_build -G Ninja --toolchain toolchain/$triple.cmake -DCMAKE_BUILD_TYPE=Release \
  -DKATA_BUILD_TESTS=OFF >$cross_build.configure.log 2>&1 || { tail -20 $cross_build.configure.log; fail "configure failed"; }
cmake --build $cross_build --target kata >$cross_build.build.log 2>&1 || { tail -40 $cross_build.build.log; fail "build failed"; }
built=$(date +%s)
readelf -h $cross_build/tools/kata | grep -q "Machine: *AArch64" || fail "$cross_build/tools/kata is not an aarch64 binary"
echo "cross-check: $cross_build/tools/kata built for aarch64 in $((built - start)) s"

out=$cross_build/cross-check
rm -rf $out
# evaluate TABLES OUT_STEM KATA...: dg's take 013 against its truth, per frame to OUT_STEM.csv.
evaluate() {
  local tables=$1 stem=$2
  shift 2
  "$@" eval --tables "$tables" --input "$hdm05/HDM_dg_kickLFront1Reps_013_120.amc" --skeleton "$hdm05/HDM_dg.asf" \
    --truth "$truth" --truth-rate 30 --out "$stem.csv" >"$stem.txt" 2>&1
}
# jobs NAME RUNNER...: the same commands for each machine, outputs in $out/NAME.
jobs() {
  local name=$1 dir=$out/$1
  shift
  mkdir -p "$dir"
  "$@" demo --out "$dir/demo" >"$dir/demo.txt" 2>&1 || fail "$name: kata demo failed ($dir/demo.txt)"
  "$@" train $plan --data-dir "$mocap" -o "$dir/kick.tables" --no-leave-one-out >"$dir/train.txt" 2>&1 ||
    fail "$name: kata train failed ($dir/train.txt)"
  evaluate "$dir/kick.tables" "$dir/eval" "$@" || fail "$name: kata eval failed ($dir/eval.txt)"
}
jobs host "$host_kata"
jobs aarch64 qemu-aarch64 -L /usr/$triple $cross_build/tools/kata
ran=$(date +%s)
# This machine's kata on the tables aarch64 wrote.
evaluate $out/aarch64/kick.tables $out/host-on-aarch64-tables "$host_kata" ||
  fail "host kata eval on the aarch64 tables failed ($out/host-on-aarch64-tables.txt)"

differences=0
differ() {
  echo "cross-check: DIFFERS: $*"
  differences=$((differences + 1))
}
# What a report says, without what may differ between two machines: timings and paths.
report() {
  sed -e "s#$out/[a-z0-9-]*#OUT#g" -e '/compute per frame\| us p50/d' "$1"
}
for f in actor_punch_120hz.trc actor_punch_30hz_30markers.trc visitor_punch_30hz.trc; do
  cmp -s $out/host/demo/$f $out/aarch64/demo/$f || differ "kata demo's $f"
done
for r in demo train eval; do
  diff <(report $out/host/$r.txt) <(report $out/aarch64/$r.txt) >$out/$r.diff || differ "kata $r's report ($out/$r.diff)"
done
tables_bytes=$(stat -c %s $out/host/kick.tables)
tables_differing=$(cmp -l $out/host/kick.tables $out/aarch64/kick.tables 2>/dev/null | wc -l || true)
echo "cross-check: the tables differ in $tables_differing of $tables_bytes bytes; what they give is compared next"
for pair in "aarch64/eval.csv:aarch64's eval on its tables" "host-on-aarch64-tables.csv:this machine's eval on aarch64's tables"; do
  csv=${pair%%:*} what=${pair#*:}
  awk -F, -f tools/cross/compare_eval.awk $out/host/eval.csv $out/$csv >$out/compare.txt ||
    differ "$what against this machine's: $(head -3 $out/compare.txt | tr '\n' ' ')"
  echo "cross-check: $what: $(tail -1 $out/compare.txt)"
done
echo "cross-check: jobs ran in $((ran - built)) s (aarch64 under qemu); outputs in $out"
[ $differences -eq 0 ] || fail "$differences differences between aarch64 and this machine"
echo "cross-check: aarch64 agrees with this machine"
