#!/bin/bash
# How much the way the capture system's axes lie in the room matters (docs/runtime.md,
# "The capture system's axes"): the whole-take cases of tools/measure/sparse_markers.sh
# with the full marker set, every user take turned about the vertical by each of the
# angles (kata convert --turn; the actor's recording is not turned, it is another
# studio), against the same independent truth. A kata whose figures do not depend on
# the axes gives one row per case for every angle. Writes CSV to stdout:
#   turn_deg,tables,motion,person,frame_median,frame_p90,pose_median_mm,pose_p90_mm
# Usage: tools/measure/capture_axes.sh [KATA]   (KATA: default build/dev/tools/kata)
# KATA_TURNS: the angles, degrees (default "0 11 22 34 45 56 67 79": a quarter turn in
#   eighths; a quarter turn itself gives the figures of 0, the candidates' axes swapped).
# Data as sparse_markers.sh (KATA_MOCAP_DIR, KATA_TRUTH_DIR).
set -euo pipefail
KATA=${1:-build/dev/tools/kata}
HERE=$(dirname "$0")
echo "turn_deg,tables,motion,person,frame_median,frame_p90,pose_median_mm,pose_p90_mm"
for turn in ${KATA_TURNS:-0 11 22 34 45 56 67 79}; do
  KATA_TURN_DEG=$turn KATA_MARKER_SETS=31 "$HERE/sparse_markers.sh" "$KATA" | tail -n +2 |
    while IFS=, read -r tables motion person _markers rest; do echo "$turn,$tables,$motion,$person,$rest"; done
done
