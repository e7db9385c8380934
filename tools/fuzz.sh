#!/usr/bin/env bash
# Long fuzzing runs of the parsers with libFuzzer (clang). Not part of the README's test
# command: the ctest label fuzz-smoke replays the seeds instead. See docs/fuzzing.md.
#   tools/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     default: 600 s, all targets
#   tools/fuzz.sh --cpu-seconds N [TARGET...]          each target until its fuzzer has
#     used N CPU seconds (utime + stime, read every second; then SIGINT, an ordinary end),
#     so a run slowed by other work still gets its time; the summary gives both
#   tools/fuzz.sh --build-only                         compile every target, run none
#     (the last step of the README's test command, so a warning or an API change that
#     breaks a fuzz target is caught by CI; about 1.5 min on 2 cores)
#   tools/fuzz.sh --merge [TARGET...]                  keep what the runs found
#     (minimises build/fuzz/corpus/TARGET into tests/fuzz/grown/TARGET with libFuzzer's
#     -merge=1: only inputs that add coverage; not natnet, whose corpus grows from the
#     real Motive packets of the data folder, which stay out of the repository)
#   tools/fuzz.sh --help                               this text
# Builds the `fuzz` preset, then runs one target at a time, growing a working corpus
# in build/fuzz/corpus/TARGET from the committed seeds and the grown corpus; crash files
# land in build/fuzz/findings/TARGET. Prints one summary line per target, with the
# seconds it really ran (a finding or a timeout stops a target early). Do not stop a
# run with SIGSTOP: the stopped time counts as the input's, and libFuzzer reports slow
# units and timeouts that are not the parser's.
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { sed -n '4,15s/^# \{0,1\}//p' "$0"; }
mode=run
case "${1:-}" in
  -h | --help) usage; exit 0 ;;
  --build-only) mode=build; shift ;;
  --cpu-seconds) mode=cpu; shift ;;
  --merge) mode=merge; shift ;;
  -*) echo "fuzz.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
esac
seconds=600
if [ "$mode" = cpu ] && [ $# -eq 0 ]; then
  echo "fuzz.sh: --cpu-seconds needs a number of seconds" >&2
  usage >&2
  exit 2
fi
if { [ "$mode" = run ] || [ "$mode" = cpu ]; } && [ $# -gt 0 ]; then
  # libFuzzer reads a time that is not a number as 0, which means no limit at all.
  if ! [[ $1 =~ ^[1-9][0-9]*$ ]]; then
    echo "fuzz.sh: the seconds must be a positive whole number, not '$1'" >&2
    usage >&2
    exit 2
  fi
  seconds=$1
  shift
fi
targets=("$@")
# The same limits for runs and merges: -rss_limit_mb and -malloc_limit_mb turn a huge
# allocation into a finding, -timeout a hang.
limits=(-rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10)

cmake --preset fuzz >/dev/null
# Every target by default, as tests/fuzz/CMakeLists.txt lists them.
[ ${#targets[@]} -gt 0 ] || mapfile -t targets <build/fuzz/tests/fuzz/fuzz_targets.txt
cmake --build --preset fuzz --target "${targets[@]/#/fuzz_}" >/dev/null
if [ "$mode" = build ]; then
  echo "fuzz: ${#targets[@]} targets built (build/fuzz/tests/fuzz), none run"
  exit 0
fi

if [ "$mode" = merge ]; then
  for t in "${targets[@]}"; do
    if [ "$t" = natnet ]; then
      echo "fuzz_natnet: not merged (its corpus grows from the real Motive packets, which stay out of the repository)"
      continue
    fi
    corpus=build/fuzz/corpus/$t grown=tests/fuzz/grown/$t
    if [ ! -d "$corpus" ]; then
      echo "fuzz_$t: no working corpus in $corpus (run it first)"
      continue
    fi
    mkdir -p "$grown"
    before=$(find "$grown" -type f | wc -l)
    "build/fuzz/tests/fuzz/fuzz_$t" -merge=1 "$grown" "$corpus" "${limits[@]}" >"build/fuzz/logs/$t.merge.log" 2>&1 || { echo "fuzz_$t: merge failed (build/fuzz/logs/$t.merge.log)"; exit 1; }
    echo "fuzz_$t: tests/fuzz/grown/$t $before -> $(find "$grown" -type f | wc -l) files, $(du -sk --apparent-size "$grown" | cut -f1) KB"
  done
  exit 0
fi

status=0
ticks=$(getconf CLK_TCK)
for t in "${targets[@]}"; do
  corpus=build/fuzz/corpus/$t findings=build/fuzz/findings/$t log=build/fuzz/logs/$t.log
  mkdir -p "$corpus" "$findings" "$(dirname "$log")"
  seeds=("tests/fuzz/corpus/$t")
  [ -d "tests/fuzz/grown/$t" ] && seeds+=("tests/fuzz/grown/$t")
  # The real Motive packets seed the NatNet decoder too, where the shared data are.
  natnet_dir=${KATA_NATNET_DIR:-../shared/data/natnet}
  if [ "$t" = natnet ] && [ -d "$natnet_dir" ]; then seeds+=("$natnet_dir"); fi
  started=$(date +%s)
  # With --cpu-seconds the wall-clock limit is a day, and the watch below stops it.
  wall_limit=$seconds
  [ "$mode" = cpu ] && wall_limit=86400
  "build/fuzz/tests/fuzz/fuzz_$t" "$corpus" "${seeds[@]}" -max_total_time="$wall_limit" \
    "${limits[@]}" -artifact_prefix="$findings/" -print_final_stats=1 >"$log" 2>&1 &
  fuzzer=$!
  # The fuzzer's own CPU time (utime + stime, fields 14 and 15 of /proc/PID/stat; the
  # command name before them is in parentheses and has no spaces here).
  cpu=0 interrupted=0
  while kill -0 "$fuzzer" 2>/dev/null; do
    if read -r -a stat <"/proc/$fuzzer/stat" 2>/dev/null; then
      cpu=$(((stat[13] + stat[14]) / ticks))
      if [ "$mode" = cpu ] && [ "$cpu" -ge "$seconds" ] && [ $interrupted -eq 0 ]; then
        kill -INT "$fuzzer"
        interrupted=1
      fi
    fi
    sleep 1
  done
  # libFuzzer ends on SIGINT as on its time limit; anything else that is not 0 is a
  # finding or a failure.
  if ! wait "$fuzzer" && [ $interrupted -eq 0 ]; then status=1; fi
  ran=$(($(date +%s) - started))
  runs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}')
  edges=$(grep -E '(DONE|pulse|NEW|REDUCE) +cov:' "$log" | tail -1 | sed -E 's/.*cov: ([0-9]+).*/\1/')
  crashes=$(find "$findings" -type f | wc -l)
  limit_word="${seconds} s"
  [ "$mode" = cpu ] && limit_word="${seconds} CPU s"
  echo "fuzz_$t: ran ${ran} s (CPU ${cpu} s) of ${limit_word}, ${runs:-?} executions, ${edges:-?} edges, corpus $(find "$corpus" -type f | wc -l) files, findings $crashes ($log)"
done
exit $status
