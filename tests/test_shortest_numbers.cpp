#include <catch2/catch.hpp>

#include <cmath>

#include <nlohmann/json.hpp>

#include "cafes/core/output.hpp"
#include "cafes/core/splitmix64.hpp"

TEST_CASE("json_text writes every number in its shortest round-trip form", "[json_text][output]") {
  // nlohmann's printer writes this one with 17 digits
  const nlohmann::json doc = {{"sag_m", 2877 / 1e6}, {"t_s", 2.0}, {"n", 3}, {"id", "t0.30000000000000004"},
                              {"tiny", 1e-7}, {"neg", -0.1 - 0.2}};
  REQUIRE(doc.dump().find("0.0028769999999999998") != std::string::npos);
  const std::string text = cafes::json_text(doc, -1);
  CHECK(text == R"({"id":"t0.30000000000000004","n":3,"neg":-0.30000000000000004,"sag_m":0.002877,"t_s":2.0,"tiny":1e-07})" "\n");
  // every double reads back exactly
  cafes::SplitMix64 rng{7};
  nlohmann::json many = nlohmann::json::array();
  for (int i = 0; i < 2000; ++i) {
    const double u = rng.uniform(0, 1);
    many.push_back(i % 2 ? std::nearbyint(u * 1e9) / 1e6 : (u - 0.5) * std::pow(10.0, i % 40 - 20));
  }
  const nlohmann::json back = nlohmann::json::parse(cafes::json_text(many, 1));
  for (std::size_t i = 0; i < many.size(); ++i) CHECK(back[i].get<double>() == many[i].get<double>());
  CHECK(cafes::json_text(many, 1).size() <= many.dump(1).size());
}
