# The sanitizer build, sourced by scripts/test.sh --sanitize and scripts/fuzz.sh so that
# both use one build (build-asan/): clang-14, ASan + UBSan, the fuzz targets linked with
# libFuzzer (CAFES_FUZZ: everything carries its coverage instrumentation), no benchmarks
# and no Python module (an instrumented library cannot load into the interpreter).
# shellcheck disable=SC2034 # used by the scripts that source this file
sanitize_cmake_args=(-DCMAKE_CXX_COMPILER=clang++-14 -DCAFES_SANITIZE=ON -DCAFES_FUZZ=ON -DCAFES_BUILD_BENCH=OFF
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1")
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
