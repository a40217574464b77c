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
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# One library: the physics models, the planners and the small shared core.
# Sources are picked up per folder so each feature lives in its own files.
file(GLOB CAFES_LIB_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/core/*.cpp
  ${PROJECT_SOURCE_DIR}/models/*.cpp
  ${PROJECT_SOURCE_DIR}/planner/*.cpp)
add_library(cafes_lib STATIC ${CAFES_LIB_SOURCES})
if(CAFES_SANITIZE)
  # CGAL 5.5's Arrangement_2 iterators static_cast base faces to the derived type, which
  # UBSan's vptr check reports (CGAL issues #5241, #7484, #9140; no fix released). Only
  # that one check is off, only for the file that uses CGAL's Boolean set operations.
  set_source_files_properties(${PROJECT_SOURCE_DIR}/planner/coverage.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
target_include_directories(cafes_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(cafes_lib PRIVATE -Wall -Wextra)
target_link_libraries(cafes_lib
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE Eigen3::Eigen CGAL::CGAL NLopt::nlopt PkgConfig::IPOPT Boost::boost)

file(GLOB CAFES_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cli/*.cpp)
add_executable(cafes ${CAFES_CLI_SOURCES})
target_compile_options(cafes PRIVATE -Wall -Wextra)
target_link_libraries(cafes PRIVATE cafes_lib CLI11::CLI11)

enable_testing()
file(GLOB CAFES_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/*.cpp)
add_executable(cafes_tests ${CAFES_TEST_SOURCES})
target_link_libraries(cafes_tests PRIVATE cafes_lib Catch2::Catch2 Eigen3::Eigen NLopt::nlopt PkgConfig::IPOPT Boost::boost)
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

if(CAFES_BUILD_BENCH)
file(GLOB CAFES_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cpp)
foreach(src ${CAFES_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE cafes_lib Eigen3::Eigen)
  target_compile_definitions(${name} PRIVATE
    CAFES_EXE="$<TARGET_FILE:cafes>" CAFES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
endif()
