#!/usr/bin/env bash
# Sets up (packages, configure, build) and runs the whole test suite.
# Usage: scripts/test.sh [--sanitize]   (--sanitize: ASan + UBSan build in build-asan/)
set -euo pipefail
case "${1:-}" in -h | --help) sed -n "2,/^set -euo/{/^#/s/^# \{0,1\}//p}" "$0"; exit 0 ;; esac
here=$(cd "$(dirname "$0")/.." && pwd)
if [ "${1:-}" = "--sanitize" ]; then
  "$here/scripts/setup.sh" "$here/build-asan" -DCAFES_SANITIZE=ON -DCAFES_BUILD_BENCH=OFF \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1"
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  ctest --test-dir "$here/build-asan" --output-on-failure -j"$(nproc)"
else
  "$here/scripts/setup.sh" "$here/build"
  ctest --test-dir "$here/build" --output-on-failure -j"$(nproc)"
fi
