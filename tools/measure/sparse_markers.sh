#!/bin/bash
# Frame and pose error against the number of user markers (docs/method.md, "Fewer
# markers"): HDM05 kicks and throws, actor bd 001, the user's markers cut from the full
# skeleton set down to 12, 8, 6 and 5 with `kata convert --markers`; personal tables
# (two or one takes of the person, played: the rest) and pooled tables (bd's other takes
# and the other person's, played: the person left out), each take a new visitor, against
# the independent truth of ../shared/data/truth. Writes CSV to stdout:
#   tables,motion,person,markers,frame_median,frame_p90,pose_median_mm,pose_p90_mm
# Usage: tools/measure/sparse_markers.sh [KATA]   (KATA: the kata binary, default build/dev/tools/kata)
# Data: KATA_MOCAP_DIR (default ../shared/data/mocap), KATA_TRUTH_DIR (default ../shared/data/truth).
# KATA_MARKER_SETS: which of the sets to measure (default "31 12 8 6 5"; "31" alone: the full set).
# KATA_EVAL_ARGS: more options for every kata eval (e.g. --no-pattern-floor).
# KATA_TURN_DEG: turn every user take about the vertical by this many degrees (kata
#   convert --turn): the takes as a capture system whose axes lie otherwise would record
#   them (tools/measure/capture_axes.sh). Default 0.
# KEEP_DIR: write the takes, the plan, and per case (TABLES-MOTION-PERSON-MARKERS) its
#   sequence, tables and per-frame CSV (kata eval --out: the frame shown and the true
#   one, the pose error) there and keep them (default: a temporary folder, removed).
set -euo pipefail
KATA=${1:-build/dev/tools/kata}
MOCAP=${KATA_MOCAP_DIR:-../shared/data/mocap}
TRUTH=${KATA_TRUTH_DIR:-../shared/data/truth}
for d in "$MOCAP/asfamc" "$TRUTH"; do [ -d "$d" ] || { echo "sparse_markers: no folder $d (set KATA_MOCAP_DIR / KATA_TRUTH_DIR)" >&2; exit 1; }; done
# The plans are written in a temporary folder, and a plan's relative paths are its folder's.
MOCAP=$(realpath "$MOCAP") TRUTH=$(realpath "$TRUTH") KATA=$(realpath "$KATA")
WORK=${KEEP_DIR:-$(mktemp -d)}; mkdir -p "$WORK"; WORK=$(realpath "$WORK")
[ -n "${KEEP_DIR:-}" ] || trap 'rm -rf "$WORK"' EXIT

declare -A SETS=(
  [31]=""
  [12]="head,upperback,thorax,root,lhumerus,rhumerus,lhand,rhand,lfemur,rfemur,lfoot,rfoot"
  [8]="root,head,lhand,rhand,lfoot,rfoot,lowerback,thorax"
  [6]="head,lhand,rhand,root,lfoot,rfoot"
  [5]="head,lhand,rhand,lfoot,rfoot"
)

takes_of() {  # motion person -> take numbers
  case "$1:$2" in
    kick:bd) echo "002 003 004 005 006" ;; kick:bk) echo "007 008 009 010 011 012" ;; kick:dg) echo "013 014 015 016 017 018" ;;
    throw:bd) echo "002 003" ;; throw:bk) echo "004 005 006" ;; throw:dg) echo "007 008 009" ;;
  esac
}
folder_of() { [ "$1" = kick ] && echo "$MOCAP/asfamc/hdm05_kickLFront" || echo "$MOCAP/asfamc/hdm05_throwBasketball"; }
clip_of() { [ "$1" = kick ] && echo kickLFront1Reps || echo throwBasketball; }

convert() {  # motion person number markers -> trc path
  local f; f=$(folder_of "$1"); local out="$WORK/$1_$2$3_$4.trc"
  if [ ! -f "$out" ]; then
    local keep=(); [ -n "${SETS[$4]}" ] && keep=(--markers "${SETS[$4]}")
    "$KATA" convert "$f/HDM_$2_$(clip_of "$1")_$3_120.amc" --skeleton "$f/HDM_$2.asf" --rate 30 "${keep[@]}" \
      --turn "${KATA_TURN_DEG:-0}" -o "$out" >/dev/null
  fi
  echo "$out"
}

measure() {  # kind motion person markers "users..." "played..."
  local kind=$1 motion=$2 person=$3 markers=$4 users=$5 played=$6 f plan seq
  local name="$kind-$motion-$person-$markers"  # this case's files: NAME.seq.toml, .tables, .csv (per frame)
  f=$(folder_of "$motion"); plan="$WORK/plan.toml"; seq="$WORK/$name.seq.toml"
  { echo "rate_hz = 30"; echo "[[motion]]"; echo "name = \"$motion\""
    echo "actor = { file = \"$f/HDM_bd_$(clip_of "$motion")_001_120.amc\", skeleton = \"$f/HDM_bd.asf\" }"
    echo "users = ["; for u in $users; do echo "  { file = \"$(convert "$motion" "${u%%:*}" "${u##*:}" "$markers")\" },"; done; echo "]"; } > "$plan"
  : > "$seq"
  for n in $played; do
    { echo "[[play]]"; echo "motion = \"$motion\""; echo "file = \"$(convert "$motion" "$person" "$n" "$markers")\""
      echo "truth = \"$TRUTH/${motion}_${person}${n}_vs_bd001.csv\""; echo "truth_rate_hz = 30"; } >> "$seq"
  done
  if ! "$KATA" train "$plan" -o "$WORK/$name.tables" --no-leave-one-out > "$WORK/train.txt" 2>&1; then
    echo "sparse_markers: $kind $motion $person $markers: $(tail -1 "$WORK/train.txt")" >&2
    echo "$kind,$motion,$person,$markers,refused,,,"; return
  fi
  # shellcheck disable=SC2086  # KATA_EVAL_ARGS: words, as typed
  "$KATA" eval --tables "$WORK/$name.tables" --sequence "$seq" --reset-each-play --json ${KATA_EVAL_ARGS:-} \
    --out "$WORK/$name.csv" > "$WORK/eval.json"
  python3 -c "import json,sys; e=json.load(open(sys.argv[1]))['frame_error']; print(','.join(['$kind','$motion','$person','$markers', '%g' % e['median'], '%g' % e['p90'], '%.0f' % e['pose_median_mm'], '%.0f' % e['pose_p90_mm']]))" "$WORK/eval.json"
}

echo "tables,motion,person,markers,frame_median,frame_p90,pose_median_mm,pose_p90_mm"
for motion in kick throw; do
  for person in dg bk; do
    other=$([ "$person" = dg ] && echo bk || echo dg)
    read -r -a own <<< "$(takes_of "$motion" "$person")"
    if [ "$motion" = kick ]; then personal_users="$person:${own[0]} $person:${own[1]}"; personal_played="${own[*]:2}"
    else personal_users="$person:${own[0]}"; personal_played="${own[*]:1}"; fi
    pooled_users=""; for n in $(takes_of "$motion" bd); do pooled_users+="bd:$n "; done
    for n in $(takes_of "$motion" "$other"); do pooled_users+="$other:$n "; done
    for markers in ${KATA_MARKER_SETS:-31 12 8 6 5}; do
      measure personal "$motion" "$person" "$markers" "$personal_users" "$personal_played"
      measure pooled "$motion" "$person" "$markers" "$pooled_users" "${own[*]}"
    done
  done
done
