#!/usr/bin/env bash
# Sets up (packages, configure, build) and runs the whole test suite.
# Usage: scripts/test.sh [--sanitize]
#   --sanitize: the suite built with clang-14 under ASan + UBSan in build-asan/ (without the
#   tests tagged [heavy] and the document tests), then every fuzz target fuzzed for
#   CAFES_FUZZ_SECONDS (default 10) s with seed CAFES_FUZZ_SEED (default 1) in that same
#   build (scripts/fuzz.sh): one sanitizer build serves both, and a run repeats the start
#   of any longer run with the same seed.
set -euo pipefail
case "${1:-}" in -h | --help) sed -n "2,/^set -euo/{/^#/s/^# \{0,1\}//p}" "$0"; exit 0 ;; esac
here=$(cd "$(dirname "$0")/.." && pwd)
if [ "${1:-}" = "--sanitize" ]; then
  # shellcheck source=scripts/sanitize.sh
  . "$here/scripts/sanitize.sh"
  "$here/scripts/setup.sh" "$here/build-asan" "${sanitize_cmake_args[@]}"
  ctest --test-dir "$here/build-asan" --output-on-failure -j"$(nproc)"
  CAFES_FUZZ_SEED=${CAFES_FUZZ_SEED:-1} "$here/scripts/fuzz.sh" "${CAFES_FUZZ_SECONDS:-10}"
else
  "$here/scripts/setup.sh" "$here/build"
  ctest --test-dir "$here/build" --output-on-failure -j"$(nproc)"
fi
