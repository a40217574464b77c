# Fuzz targets: fuzz_<name>.cpp, each a libFuzzer LLVMFuzzerTestOneInput over one input
# format. With CAFES_FUZZ (clang): linked with libFuzzer (scripts/fuzz.sh runs them), and
# CTest replays each target's inputs with -runs=0. Otherwise: linked with replay_main.cpp,
# which CTest runs on the same inputs. The inputs of a target are the regression corpus of
# its format (corpus/<format>/: every input fuzzing ever broke something with, and seeds
# for formats data/ does not hold) and the bundled documents of that format, except for
# cli_design: designing a bundled greenhouse takes from 30 s to minutes under the sanitizers
# (the release suite designs each of them), so it starts from its corpus, which holds a
# valid greenhouse too.
add_library(cafes_fuzz_support STATIC fuzz_support.cpp fuzz_cli.cpp)
target_link_libraries(cafes_fuzz_support PUBLIC cafes_cli)
target_compile_definitions(cafes_fuzz_support PRIVATE CAFES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

set(data ${PROJECT_SOURCE_DIR}/data)
set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(CAFES_FUZZ_TARGETS
  "rig:${corpus}/rig:${data}/rigs"
  "scenario:${corpus}/scenario:${data}/scenarios"
  "schedule:${corpus}/schedule"
  "greenhouse:${corpus}/greenhouse:${data}/greenhouses"
  "loads:${corpus}/loads"
  "house_tasks:${corpus}/house_tasks:${data}/houses"
  "calibration_logs:${corpus}/calibration_logs"
  "cli_sag:${corpus}/rig:${data}/rigs"
  "cli_scale:${corpus}/rig:${data}/rigs"
  "cli_plan:${corpus}/scenario:${data}/scenarios"
  "cli_verify:${corpus}/schedule"
  "cli_simulate:${corpus}/schedule"
  "cli_design:${corpus}/greenhouse")

set(lines "")
foreach(entry ${CAFES_FUZZ_TARGETS})
  string(REPLACE ":" ";" parts ${entry})
  list(POP_FRONT parts name)
  if(CAFES_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_test(NAME "fuzz regression corpus: ${name}" COMMAND fuzz_${name} -runs=0 ${parts})
  else()
    add_executable(fuzz_${name} fuzz_${name}.cpp replay_main.cpp)
    add_test(NAME "fuzz regression corpus: ${name}" COMMAND fuzz_${name} ${parts})
  endif()
  target_link_libraries(fuzz_${name} PRIVATE cafes_fuzz_support)
  set_tests_properties("fuzz regression corpus: ${name}" PROPERTIES TIMEOUT 300)
  list(JOIN parts " " dirs)
  string(APPEND lines "${name} ${dirs}\n")
endforeach()
# For scripts/fuzz.sh: one line per target, its name and its input directories.
file(WRITE ${PROJECT_BINARY_DIR}/fuzz_targets.txt "${lines}")
