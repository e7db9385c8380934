#!/usr/bin/env bash
# Makes the figures of docs/figures/ (README, docs/figures.md) from the real recordings
# in ../shared/data/mocap, each by the kata command printed before it:
#   kick-strip.png         kata render: a held-back HDM05 user's (bd) front kick beside
#                          the actor frames kata shows for it (the paper's Figures 6-8)
#   kick-strip-bk.png      kata render: a held-out take of the training user bk, who
#                          kicks lower than the actor
#   segmentation-135_04.svg kata segment --plot: CMU 135_04 (karate front kicks, mae-geri,
#                          right, left, right) cut into simple motions (the paper's
#                          Figure 5; the 43 s Empi kata 135_02 makes an unreadable plot
#                          of 360 KB)
#   latency.svg            kata bench --plot: wake-up lateness of the real loop and of a
#                          bare loop (the latency histograms)
#
# Run from anywhere: tools/make-figures.sh [OUT_DIR]. Settings (environment):
#   KATA            the kata binary (default build/dev/tools/kata/kata, then build/dev/tools/kata)
#   KATA_MOCAP_DIR  the real data (default ../shared/data/mocap beside the source tree)
#   BENCH_SECONDS   the duration of kata bench (default 10)
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
out=${1:-docs/figures}
mocap=${KATA_MOCAP_DIR:-../shared/data/mocap}
bench_seconds=${BENCH_SECONDS:-10}
kata=${KATA:-}
if [[ -z $kata ]]; then
  for candidate in build/dev/tools/kata/kata build/dev/tools/kata; do
    if [[ -f $candidate && -x $candidate ]]; then kata=$candidate; break; fi
  done
fi
if [[ -z $kata || ! -x $kata ]]; then
  echo "make-figures: no kata binary (build it: cmake --build --preset dev --target kata, or set KATA)" >&2
  exit 1
fi
kick=$mocap/asfamc/hdm05_kickLFront
for needed in "$kick/HDM_bd.asf" "$mocap/asfamc/cmu135/135_04.amc" "$mocap/asfamc/cmu135/135.asf"; do
  if [[ ! -f $needed ]]; then
    echo "make-figures: $needed not found: set KATA_MOCAP_DIR to the folder of ../shared/data/mocap" >&2
    exit 1
  fi
done
mkdir -p "$out"
# The training plan and tables (kept for a look; the build folder is not committed).
work=build/figures
mkdir -p "$work"

# Prints the command, then runs it.
run() {
  printf '\n$'
  printf ' %q' "$@"
  printf '\n'
  "$@"
}

# Tables of the HDM05 left front kick (plan paths are relative to the plan's folder:
# absolute here).
kick_abs=$(cd "$kick" && pwd)
# Actor dg's take 015, user bk's takes 007 and 008. User bd is held back: no take of bd
# is in the training. (dg as the actor, not bd: HDM05 recorded dg facing about 100 deg
# away from bd and bk, and the regression reads root-relative coordinates in the room's
# axes, so tables trained on bk do not carry over to dg as a user; docs/figures.md.)
cat >"$work/kick.toml" <<EOF
rate_hz = 30
align = "dtw"
[[motion]]
name = "front_kick"
actor = { file = "$kick_abs/HDM_dg_kickLFront1Reps_015_120.amc", skeleton = "$kick_abs/HDM_dg.asf" }
users = [ { file = "$kick_abs/HDM_bk_kickLFront1Reps_007_120.amc", skeleton = "$kick_abs/HDM_bk.asf" },
          { file = "$kick_abs/HDM_bk_kickLFront1Reps_008_120.amc", skeleton = "$kick_abs/HDM_bk.asf" } ]
EOF
echo "training plan $work/kick.toml:"
sed 's/^/  /' "$work/kick.toml"
run "$kata" train "$work/kick.toml" -o "$work/kick.tables"

run "$kata" render --tables "$work/kick.tables" --input "$kick/HDM_bd_kickLFront1Reps_003_120.amc" \
  --skeleton "$kick/HDM_bd.asf" --strip "$out/kick-strip.png" --frames 8

run "$kata" render --tables "$work/kick.tables" --input "$kick/HDM_bk_kickLFront1Reps_009_120.amc" \
  --skeleton "$kick/HDM_bk.asf" --strip "$out/kick-strip-bk.png" --frames 8

run "$kata" segment "$mocap/asfamc/cmu135/135_04.amc" --skeleton "$mocap/asfamc/cmu135/135.asf" \
  --plot "$out/segmentation-135_04.svg"

run "$kata" bench --tables "$work/kick.tables" --source "replay:$kick/HDM_bd_kickLFront1Reps_003_120.amc" \
  --skeleton "$kick/HDM_bd.asf" --rate 30 --duration-s "$bench_seconds" --window-s 0.5 --plot "$out/latency.svg"

echo
ls -l "$out"
