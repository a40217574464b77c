#!/usr/bin/env bash
# Fuzzes every libFuzzer target in tests/fuzz/ under ASan + UBSan, in the sanitizer build
# of scripts/test.sh --sanitize (build-asan/, scripts/sanitize.sh; configured and built
# here when missing).
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   (default: 60 s per target, every target)
# CAFES_FUZZ_SEED=N fixes libFuzzer's random seed (default 0: a new one each run), so that
# a run repeats the inputs of an earlier one with that seed, as far as it gets in its time.
# Each target starts from its regression corpus and the bundled documents of its format
# and grows a working corpus in build-asan/corpus/TARGET (kept between runs). An input
# that crashes, trips a sanitizer, exits 3 or runs longer than 30 s is written to
# build-asan/artifacts/TARGET/ and makes the script fail: copy it into the target's
# regression corpus (tests/fuzz/corpus/FORMAT/) with the fix, so CTest replays it.
set -euo pipefail
case "${1:-}" in -h | --help) sed -n "2,/^set -euo/{/^#/s/^# \{0,1\}//p}" "$0"; exit 0 ;; esac
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
shift || true
build=$here/build-asan
# shellcheck source=scripts/sanitize.sh
. "$here/scripts/sanitize.sh"
if [ ! -f "$build/fuzz_targets.txt" ] || ! grep -q '^CAFES_FUZZ:BOOL=ON' "$build/CMakeCache.txt"; then
  "$here/scripts/setup.sh" "$build" "${sanitize_cmake_args[@]}"
fi
mapfile -t lines <"$build/fuzz_targets.txt"
targets=()
for line in "${lines[@]}"; do targets+=("fuzz_${line%% *}"); done
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}"

failed=()
for line in "${lines[@]}"; do
  read -r name dirs <<<"$line"
  if [ $# -gt 0 ] && ! printf '%s\n' "$@" | grep -qx "$name"; then continue; fi
  corpus=$build/corpus/$name artifacts=$build/artifacts/$name
  mkdir -p "$corpus" "$artifacts"
  echo "fuzz.sh: $name for $seconds s" >&2
  # shellcheck disable=SC2086 # $dirs: the target's seed directories
  if ! "$build/tests/fuzz/fuzz_$name" "$corpus" $dirs -max_total_time="$seconds" -timeout=30 \
    -rss_limit_mb=4096 -max_len=1048576 -seed="${CAFES_FUZZ_SEED:-0}" -artifact_prefix="$artifacts/" -print_final_stats=1 \
    2>"$build/fuzz_$name.log"; then
    failed+=("$name")
    tail -n 40 "$build/fuzz_$name.log" >&2
  fi
  grep -E '^stat::number_of_executed_units|^stat::peak_rss_mb' "$build/fuzz_$name.log" | sed "s/^/  $name /" >&2 || true
  echo "  $name: $(find "$corpus" -type f | wc -l) inputs in the working corpus" >&2
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: findings in ${failed[*]} (inputs in $build/artifacts/)" >&2
  exit 1
fi
echo "fuzz.sh: nothing found" >&2
