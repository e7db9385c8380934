#!/usr/bin/env bash
# clang-tidy (.clang-tidy) over the given sources, or every source of engine/, hal/,
# platform/ and tools/, with the dev build's compile commands (configure it first:
# cmake --preset dev). Prints the findings; exits 1 when there are any.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${KATA_TIDY_BUILD:-build/dev}
if [ ! -f "$build/compile_commands.json" ]; then
  echo "tidy: no $build/compile_commands.json (cmake --preset dev writes it)" >&2
  exit 2
fi
if [ $# -gt 0 ]; then files=("$@"); else mapfile -t files < <(git ls-files 'engine/*.cpp' 'hal/*.cpp' 'platform/*.cpp' 'tools/*.cpp'); fi
# The dev build is GCC's: its GCC-only warning flags are unknown to clang.
clang-tidy -p "$build" --quiet --extra-arg=-Wno-unknown-warning-option "${files[@]}"
