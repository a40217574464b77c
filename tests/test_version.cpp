// `cafes --version` and cafes::build_info(): the numbers CMake found are the ones of the
// headers the build compiles against.
#include <catch2/catch.hpp>

#include <CGAL/version_macros.h>
#include <IpoptConfig.h>
#include <nlopt.h>

#include <Eigen/Core>
#include <boost/version.hpp>
#include <nlohmann/json.hpp>

#include <string>

#include "cafes/core/version.hpp"
#include "tests/support/cli_util.hpp"

TEST_CASE("the build info names the versions of the headers it was compiled with", "[version]") {
  const cafes::BuildInfo& b = cafes::build_info();
  CHECK(std::string(b.cafes) == cafes::version());
  CHECK(cafes::generator() == std::string("cafes ") + cafes::version());
  CHECK(std::string(b.ipopt) == IPOPT_VERSION);
  int major = 0, minor = 0, bugfix = 0;
  nlopt_version(&major, &minor, &bugfix);
  CHECK(std::string(b.nlopt) == std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(bugfix));
  CHECK(std::string(b.cgal) == CGAL_VERSION_STR);
  CHECK(std::string(b.eigen) == std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                                    std::to_string(EIGEN_MINOR_VERSION));
  CHECK(std::string(b.boost) == std::to_string(BOOST_VERSION / 100000) + "." + std::to_string(BOOST_VERSION / 100 % 1000) +
                                    "." + std::to_string(BOOST_VERSION % 100));
  CHECK(std::string(b.nlohmann_json) == std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                                            std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                                            std::to_string(NLOHMANN_JSON_VERSION_PATCH));
}

TEST_CASE("cafes --version prints the program's and the libraries' versions", "[version][cli]") {
  const auto r = cafes::test::run_cafes({"--version"});
  REQUIRE(r.exit_code == 0);
  const cafes::BuildInfo& b = cafes::build_info();
  CHECK(r.out.rfind(std::string("cafes ") + b.cafes + "\n", 0) == 0);
  for (const std::string& line : {std::string("Ipopt ") + b.ipopt, std::string("NLopt ") + b.nlopt,
                                  std::string("CGAL ") + b.cgal, std::string("Eigen ") + b.eigen,
                                  std::string("Boost ") + b.boost}) {
    CHECK(r.out.find(line + "\n") != std::string::npos);
  }
}
