#!/usr/bin/env bash
# The README's five-minute tour, run as it stands: the sh block after <!-- tour -->,
# from the checkout, with the kata under test (KATA) and the output folder
# (KATA_TOUR_OUT) the test gives. Fails when any command of the tour fails, or when the
# files it promises are not there.
set -euo pipefail
readme="$1"
block=$(awk '/<!-- tour -->/{found=1; next} found && /^```sh/{inside=1; next} inside && /^```/{exit} inside {print}' "$readme")
if [ -z "$block" ]; then
  echo "readme tour: no sh block after <!-- tour --> in $readme" >&2
  exit 1
fi
cd "$(dirname "$readme")"
# The one setting of the shared data, as the tests read it: the environment, else the
# build's default.
export KATA_MOCAP_DIR=${KATA_MOCAP_DIR:-${KATA_MOCAP_DIR_DEFAULT:-../shared/data/mocap}}
if [ ! -d "$KATA_MOCAP_DIR" ]; then
  echo "readme tour: the shared recordings are not at $KATA_MOCAP_DIR (set KATA_MOCAP_DIR)" >&2
  exit 1
fi
rm -rf "$KATA_TOUR_OUT"
bash -euo pipefail -c "$block"
for f in segments.svg kick.tables kick-strip.png frames/pose_000000.png; do
  if [ ! -s "$KATA_TOUR_OUT/$f" ]; then
    echo "readme tour: $KATA_TOUR_OUT/$f was not written" >&2
    exit 1
  fi
done
echo "readme tour: every command ran and wrote its files"
