#pragma once
/// The library's version (one number, set in CMake's `project(VERSION)`) and the versions
/// of the libraries it was built with.
#include <string>

namespace cafes {

/// "0.1.0".
const char* version();
/// "cafes 0.1.0": the `generator` of every document the library writes.
std::string generator();

/// Versions of the libraries the build found (CMake's find_package), "major.minor.patch".
struct BuildInfo {
  const char* cafes;
  const char* ipopt;
  const char* nlopt;
  const char* cgal;
  const char* eigen;
  const char* boost;
  const char* nlohmann_json;
};
const BuildInfo& build_info();

}  // namespace cafes
