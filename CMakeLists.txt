cmake_minimum_required(VERSION 3.22)
project(cafes VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CAFES_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CAFES_BUILD_BENCH "Build the benchmarks in bench/" ON)
if(CAFES_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Fuzz targets linked with libFuzzer (clang only; scripts/fuzz.sh): everything is built
# with its coverage instrumentation.
option(CAFES_FUZZ "Link the fuzz targets in tests/fuzz/ with libFuzzer (needs clang)" OFF)
if(CAFES_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # The sloppiness lets ccache cache the compiles that use the test binary's precompiled
  # header (without it, every test file is compiled anew in every build directory).
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime ${CCACHE_PROGRAM})
endif()

find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Catch2 2 REQUIRED)
find_package(CGAL REQUIRED)
find_package(NLopt REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)

include(GNUInstallDirs)

# Public headers are included as <cafes/...>, in the tree as after installing: the
# build tree gets include/cafes -> the source root.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include)
file(CREATE_LINK ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/include/cafes SYMBOLIC)

# One library per folder, each with only the dependencies it needs:
#   cafes_core    core/                             JSON reading, output files, SVG
#   cafes_models  models/ (+ models/detail/)        physics: rig, kinematics, clamp, sag, dynamics
#   cafes_motion  planner/motion/ (+ engine/)       scenario, planner, schedule, verifier
#   cafes_design  planner/design/ (+ nlp/, pipeline/) greenhouse, coverage (CGAL), design (Ipopt, NLopt, planner)
#   cafes_house   planner/house/                    house task lists, every line planned in parallel
#   cafes_control control/                          protocol, TCP/MQTT transports, twin, executive, calibration
function(cafes_library name)
  cmake_parse_arguments(ARG "" "" "DIRS" ${ARGN})
  set(sources)
  foreach(dir ${ARG_DIRS})
    file(GLOB dir_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.cpp)
    list(APPEND sources ${dir_sources})
  endforeach()
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  # position-independent, so that the Python module links these same objects
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  string(REPLACE "cafes_" "" export_name ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${export_name})
endfunction()

cafes_library(cafes_core DIRS core)
target_link_libraries(cafes_core PUBLIC nlohmann_json::nlohmann_json Threads::Threads)
# The one version number (project VERSION) and the dependencies' as found here.
set_source_files_properties(${PROJECT_SOURCE_DIR}/core/version.cpp PROPERTIES COMPILE_DEFINITIONS
  "CAFES_VERSION=\"${PROJECT_VERSION}\";CAFES_IPOPT_VERSION=\"${IPOPT_VERSION}\";CAFES_NLOPT_VERSION=\"${NLopt_VERSION}\";CAFES_CGAL_VERSION=\"${CGAL_VERSION}\";CAFES_EIGEN_VERSION=\"${Eigen3_VERSION}\";CAFES_BOOST_VERSION=\"${Boost_VERSION_STRING}\";CAFES_NLOHMANN_JSON_VERSION=\"${nlohmann_json_VERSION}\"")

cafes_library(cafes_models DIRS models models/detail)
target_link_libraries(cafes_models PUBLIC cafes_core PRIVATE Eigen3::Eigen Boost::boost)

cafes_library(cafes_motion DIRS planner/motion planner/motion/engine)
target_link_libraries(cafes_motion PUBLIC cafes_models)

cafes_library(cafes_design DIRS planner/design planner/design/nlp planner/design/pipeline)
target_link_libraries(cafes_design PUBLIC cafes_models cafes_motion PRIVATE Eigen3::Eigen CGAL::CGAL NLopt::nlopt PkgConfig::IPOPT)
if(CAFES_SANITIZE)
  # CGAL 5.5's Arrangement_2 iterators static_cast base faces to the derived type, which
  # UBSan's vptr check reports (CGAL issues #5241, #7484, #9140; no fix released). Only
  # that one check is off, only for the file that uses CGAL's Boolean set operations.
  set_source_files_properties(${PROJECT_SOURCE_DIR}/planner/design/coverage.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()

cafes_library(cafes_control DIRS control)
target_link_libraries(cafes_control PUBLIC cafes_motion PRIVATE PkgConfig::MOSQUITTO NLopt::nlopt Eigen3::Eigen PkgConfig::IPOPT)

cafes_library(cafes_house DIRS planner/house)
target_link_libraries(cafes_house PUBLIC cafes_motion cafes_design)

# Everything the library offers, as one target.
add_library(cafes_all INTERFACE)
target_link_libraries(cafes_all INTERFACE cafes_core cafes_models cafes_motion cafes_design cafes_house cafes_control)
set_target_properties(cafes_all PROPERTIES EXPORT_NAME cafes)
add_library(cafes::cafes ALIAS cafes_all)

# The subcommands as a library (the fuzz targets run them in-process); main.cpp wires them.
file(GLOB CAFES_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM CAFES_CLI_SOURCES ${PROJECT_SOURCE_DIR}/cli/main.cpp)
add_library(cafes_cli STATIC ${CAFES_CLI_SOURCES})
target_include_directories(cafes_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(cafes_cli PRIVATE -Wall -Wextra)
target_link_libraries(cafes_cli PUBLIC cafes::cafes CLI11::CLI11)
add_executable(cafes ${PROJECT_SOURCE_DIR}/cli/main.cpp)
target_compile_options(cafes PRIVATE -Wall -Wextra)
target_link_libraries(cafes PRIVATE cafes_cli)

# ---- the Python module `cafes` (python/), linking the same static libraries
option(CAFES_BUILD_PYTHON "Build the Python module (pybind11)" ON)
set(CAFES_PYTHON /usr/bin/python3 CACHE FILEPATH "Python 3 (with jsonschema and pytest) for the module and the document tests")
if(CAFES_SANITIZE)
  set(CAFES_BUILD_PYTHON OFF)  # an ASan library cannot load into an uninstrumented interpreter
endif()
if(CAFES_BUILD_PYTHON)
  set(Python_EXECUTABLE ${CAFES_PYTHON})
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG REQUIRED)
  pybind11_add_module(cafes_python MODULE ${PROJECT_SOURCE_DIR}/python/cafes_module.cpp)
  set_target_properties(cafes_python PROPERTIES OUTPUT_NAME cafes LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
  target_link_libraries(cafes_python PRIVATE cafes::cafes)
  set(CAFES_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages
      CACHE STRING "Where `cmake --install` puts the Python module, relative to the prefix")
endif()

# ---- cmake --install: headers under include/cafes/ (the public ones: not models/detail,
# planner/motion/engine, planner/design/nlp or planner/design/pipeline), the libraries,
# the package config (find_package(cafes) -> cafes::cafes), the executable, the Python
# module, the schemas and the example data under share/cafes/.
include(CMakePackageConfigHelpers)
set(CAFES_SHARE_DIR ${CMAKE_INSTALL_DATADIR}/cafes)
set(CAFES_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cafes)
install(FILES ${PROJECT_SOURCE_DIR}/cafes.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cafes)
foreach(dir core models planner/motion planner/design planner/house control)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cafes/${dir}
          FILES_MATCHING PATTERN "*.hpp"
          PATTERN detail EXCLUDE PATTERN engine EXCLUDE PATTERN nlp EXCLUDE PATTERN pipeline EXCLUDE)
endforeach()
install(TARGETS cafes_core cafes_models cafes_motion cafes_design cafes_house cafes_control cafes_all EXPORT cafesTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT cafesTargets NAMESPACE cafes:: DESTINATION ${CAFES_CMAKE_DIR})
if(NOT CAFES_BUILD_PYTHON)
  set(CAFES_PYTHON_INSTALL_DIR "")
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/cafesConfig.cmake.in ${PROJECT_BINARY_DIR}/cafesConfig.cmake
                              INSTALL_DESTINATION ${CAFES_CMAKE_DIR} PATH_VARS CAFES_SHARE_DIR CAFES_PYTHON_INSTALL_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cafesConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cafesConfig.cmake ${PROJECT_BINARY_DIR}/cafesConfigVersion.cmake
        DESTINATION ${CAFES_CMAKE_DIR})
install(TARGETS cafes RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(CAFES_BUILD_PYTHON)
  install(TARGETS cafes_python LIBRARY DESTINATION ${CAFES_PYTHON_INSTALL_DIR})
endif()
foreach(dir schemas rigs scenarios greenhouses loads)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/${dir} DESTINATION ${CAFES_SHARE_DIR})
endforeach()

enable_testing()
file(GLOB CAFES_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/tests/support/*.cpp)
add_executable(cafes_tests ${CAFES_TEST_SOURCES})
target_include_directories(cafes_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(cafes_tests PRIVATE cafes::cafes Catch2::Catch2 Eigen3::Eigen NLopt::nlopt PkgConfig::IPOPT Boost::boost)
target_compile_definitions(cafes_tests PRIVATE
  CAFES_EXE="$<TARGET_FILE:cafes>"
  CAFES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cafes_tests cafes)
if(CAFES_SANITIZE)
  target_compile_definitions(cafes_tests PRIVATE CAFES_SANITIZED=1)
endif()
# Catch2 and nlohmann/json are parsed once for all test files.
target_precompile_headers(cafes_tests PRIVATE <catch2/catch.hpp> <nlohmann/json.hpp> <string> <vector>)
# clang writes a timestamp into a precompiled header unless told not to (ccache needs it not to).
target_compile_options(cafes_tests PRIVATE $<$<CXX_COMPILER_ID:Clang>:SHELL:-Xclang -fno-pch-timestamp>)
set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
include(Catch)
# A test whose name CTest cannot pass back (a ';' splits it) would match nothing: with
# --warn NoTests that run fails instead of passing with no test run.
# The sanitizer build (20-60x slower) leaves out the tests tagged [heavy]: the same code as
# the others, at a larger size or over many runs (brute-force comparisons, whole designs,
# calibration fits); the release suite runs them.
set(CAFES_TEST_SPEC "")
if(CAFES_SANITIZE)
  set(CAFES_TEST_SPEC "~[heavy]")
endif()
catch_discover_tests(cafes_tests TEST_SPEC ${CAFES_TEST_SPEC} EXTRA_ARGS --warn NoTests)
add_subdirectory(tests/fuzz)

# Document tests (Debian's Python: it sees python3-jsonschema). tests/test_readme.py runs
# the commands README.md and docs/ show; tests/test_schemas.py validates the bundled inputs
# and everything those commands wrote against data/schemas/. They check documents, not
# memory: the release suite runs them, the sanitizer build does not.
if(NOT CAFES_SANITIZE)
  # A build without benchmarks does not check that they exist.
  set(CAFES_README_FLAGS "")
  if(NOT CAFES_BUILD_BENCH)
    set(CAFES_README_FLAGS --no-bench)
  endif()
  add_test(NAME readme.commands
           COMMAND ${CAFES_PYTHON} ${PROJECT_SOURCE_DIR}/tests/test_readme.py --source ${PROJECT_SOURCE_DIR}
                   --build ${PROJECT_BINARY_DIR} --work ${PROJECT_BINARY_DIR}/readme-run ${CAFES_README_FLAGS})
  set_tests_properties(readme.commands PROPERTIES FIXTURES_SETUP readme_outputs TIMEOUT 600)
  add_test(NAME schemas.documents
           COMMAND ${CAFES_PYTHON} ${PROJECT_SOURCE_DIR}/tests/test_schemas.py --source ${PROJECT_SOURCE_DIR}
                   --outputs ${PROJECT_BINARY_DIR}/readme-run)
  set_tests_properties(schemas.documents PROPERTIES FIXTURES_REQUIRED readme_outputs)
  # tests/test_schema_mutations.py: the loaders refuse what the closed schemas refuse
  add_test(NAME schemas.mutations
           COMMAND ${CAFES_PYTHON} ${PROJECT_SOURCE_DIR}/tests/test_schema_mutations.py --source ${PROJECT_SOURCE_DIR}
                   --build ${PROJECT_BINARY_DIR})
endif()

if(CAFES_BUILD_BENCH)
file(GLOB CAFES_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cpp)
foreach(src ${CAFES_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${PROJECT_SOURCE_DIR}/tests/support/cli_util.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE cafes::cafes Eigen3::Eigen CLI11::CLI11)
  target_compile_definitions(${name} PRIVATE
    CAFES_EXE="$<TARGET_FILE:cafes>" CAFES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
endif()

if(CAFES_BUILD_PYTHON)
  # The Python module from the build tree (pytest), and the installed package used from
  # outside: `cmake --install` into a temporary prefix, examples/consumer/ built against
  # it, `import cafes` from there (tests/test_install.cmake; nothing of the library is
  # compiled again).
  add_test(NAME python.module
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python CAFES_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                   CAFES_EXE=$<TARGET_FILE:cafes>
                   ${CAFES_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/test_python.py)
  add_test(NAME install.consumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DPYTHON=${CAFES_PYTHON} -DPYTHON_DIR=${CAFES_PYTHON_INSTALL_DIR}
                   -DCXX=${CMAKE_CXX_COMPILER} -DLAUNCHER=${CCACHE_PROGRAM}
                   -P ${PROJECT_SOURCE_DIR}/tests/test_install.cmake)
endif()
