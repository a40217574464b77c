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

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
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
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
endfunction()

cafes_library(cafes_core DIRS core)
target_link_libraries(cafes_core PUBLIC nlohmann_json::nlohmann_json Threads::Threads)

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
target_link_libraries(cafes_control PUBLIC cafes_motion PRIVATE PkgConfig::MOSQUITTO NLopt::nlopt)

cafes_library(cafes_house DIRS planner/house)
target_link_libraries(cafes_house PUBLIC cafes_motion cafes_design)

# Everything the library offers, as one target.
add_library(cafes_all INTERFACE)
target_link_libraries(cafes_all INTERFACE cafes_core cafes_models cafes_motion cafes_design cafes_house cafes_control)
add_library(cafes::cafes ALIAS cafes_all)

file(GLOB CAFES_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cli/*.cpp)
add_executable(cafes ${CAFES_CLI_SOURCES})
target_include_directories(cafes PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(cafes PRIVATE -Wall -Wextra)
target_link_libraries(cafes PRIVATE cafes::cafes CLI11::CLI11)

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
set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
include(Catch)
catch_discover_tests(cafes_tests)

# Document tests (Debian's Python: it sees python3-jsonschema). tests/test_readme.py runs
# the commands README.md and docs/ show; tests/test_schemas.py validates the bundled inputs
# and everything those commands wrote against data/schemas/.
set(CAFES_PYTHON /usr/bin/python3 CACHE FILEPATH "Python 3 with jsonschema, for the document tests")
add_test(NAME readme.commands
         COMMAND ${CAFES_PYTHON} ${PROJECT_SOURCE_DIR}/tests/test_readme.py --source ${PROJECT_SOURCE_DIR}
                 --build ${PROJECT_BINARY_DIR} --work ${PROJECT_BINARY_DIR}/readme-run)
set_tests_properties(readme.commands PROPERTIES FIXTURES_SETUP readme_outputs TIMEOUT 600)
add_test(NAME schemas.documents
         COMMAND ${CAFES_PYTHON} ${PROJECT_SOURCE_DIR}/tests/test_schemas.py --source ${PROJECT_SOURCE_DIR}
                 --outputs ${PROJECT_BINARY_DIR}/readme-run)
set_tests_properties(schemas.documents PROPERTIES FIXTURES_REQUIRED readme_outputs)

if(CAFES_BUILD_BENCH)
file(GLOB CAFES_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cpp)
foreach(src ${CAFES_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${PROJECT_SOURCE_DIR}/tests/support/cli_util.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE cafes::cafes Eigen3::Eigen)
  target_compile_definitions(${name} PRIVATE
    CAFES_EXE="$<TARGET_FILE:cafes>" CAFES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
endif()
