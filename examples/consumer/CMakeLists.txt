# A project outside the tree that uses the installed cafes package:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-consumer && build-consumer/consumer <prefix>/share/cafes
cmake_minimum_required(VERSION 3.22)
project(cafes_consumer LANGUAGES CXX)

find_package(cafes 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_compile_features(consumer PRIVATE cxx_std_20)
target_link_libraries(consumer PRIVATE cafes::cafes)
