#!/usr/bin/env bash
# Long fuzzing runs of the parsers with libFuzzer (clang). Not part of the README's test
# command: the ctest label fuzz-smoke replays the seeds instead. See docs/fuzzing.md.
#   tools/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     default: 600 s, all targets
#   tools/fuzz.sh --build-only                         compile every target, run none
#     (the last step of the README's test command, so a warning or an API change that
#     breaks a fuzz target is caught by CI; about 1.5 min on 2 cores)
# Builds the `fuzz` preset, then runs one target at a time, growing a working corpus
# in build/fuzz/corpus/TARGET from the committed seeds; crash files land in
# build/fuzz/findings/TARGET. Prints one summary line per target.
set -euo pipefail
cd "$(dirname "$0")/.."
build_only=0
if [ "${1:-}" = "--build-only" ]; then
  build_only=1
  shift
fi
seconds=${1:-600}
shift || true
targets=("$@")

cmake --preset fuzz >/dev/null
# Every target by default, as tests/fuzz/CMakeLists.txt lists them.
[ ${#targets[@]} -gt 0 ] || mapfile -t targets <build/fuzz/tests/fuzz/fuzz_targets.txt
cmake --build --preset fuzz --target "${targets[@]/#/fuzz_}" >/dev/null
if [ "$build_only" = 1 ]; then
  echo "fuzz: ${#targets[@]} targets built (build/fuzz/tests/fuzz), none run"
  exit 0
fi

status=0
for t in "${targets[@]}"; do
  corpus=build/fuzz/corpus/$t findings=build/fuzz/findings/$t log=build/fuzz/logs/$t.log
  mkdir -p "$corpus" "$findings" "$(dirname "$log")"
  # -rss_limit_mb and -malloc_limit_mb turn a huge allocation into a finding.
  seeds=("tests/fuzz/corpus/$t")
  # The real Motive packets seed the NatNet decoder too, where the shared data are.
  natnet_dir=${KATA_NATNET_DIR:-../shared/data/natnet}
  if [ "$t" = natnet ] && [ -d "$natnet_dir" ]; then seeds+=("$natnet_dir"); fi
  if ! "build/fuzz/tests/fuzz/fuzz_$t" "$corpus" "${seeds[@]}" -max_total_time="$seconds" \
      -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 -artifact_prefix="$findings/" -print_final_stats=1 \
      >"$log" 2>&1; then
    status=1
  fi
  runs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}')
  crashes=$(find "$findings" -type f | wc -l)
  echo "fuzz_$t: ${seconds} s, ${runs:-?} executions, corpus $(find "$corpus" -type f | wc -l) files, findings $crashes ($log)"
done
exit $status
