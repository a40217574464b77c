// `cafes design` as a user runs it: output contract, exit codes, no output on bad input.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "tests/support/cli_util.hpp"

using cafes::test::file_exists;
using cafes::test::read_file;
using cafes::test::run_cafes;
using cafes::test::source_path;
using cafes::test::temp_dir;
using cafes::test::write_file;
using nlohmann::json;

TEST_CASE("cafes design: the small house, JSON contract and SVG", "[design][cli]") {
  const std::string dir = temp_dir();
  const auto r = run_cafes({"design", source_path("data/greenhouses/tunnel-4x2.json"), "-o", dir + "/d.json", "--svg",
                            dir + "/d.svg"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json d = json::parse(read_file(dir + "/d.json"));
  CHECK(d["format"] == "cafes.design/3");
  CHECK(d["status"] == "optimal");
  REQUIRE(d["lines"].size() == 1);
  const json& l = d["lines"][0];
  for (const char* key : {"y_m", "supports_m", "pretension_per_cable_N", "cafes", "worst_sag_m", "max_tension_per_cable_N"}) {
    CHECK(l.contains(key));
  }
  CHECK(l["worst_sag_m"].get<double>() <= 0.01);
  CHECK(d["coverage"].get<double>() > 0.99);
  CHECK(d["cost"].get<double>() > 0);
  bool sag_found = false;
  for (const json& c : d["constraints"]) {
    for (const char* key : {"name", "value", "limit", "slack", "binding", "multiplier"}) CHECK(c.contains(key));
    if (c["name"] == "line[0].worst_sag") {
      sag_found = true;
      CHECK(c["multiplier"].get<double>() >= 0);
    }
  }
  CHECK(sag_found);
  CHECK(!d["trade_off"].empty());
  CHECK(d["solver"]["ipopt"]["status"] == "Solve_Succeeded");
  const std::string svg = read_file(dir + "/d.svg");
  CHECK(svg.find("<svg") != std::string::npos);
  CHECK(svg.find("at the worst placement") != std::string::npos);
  // Deterministic: the same input gives the same bytes.
  const auto again = run_cafes({"design", source_path("data/greenhouses/tunnel-4x2.json"), "--quiet"});
  REQUIRE(again.exit_code == 0);
  CHECK(again.out == read_file(dir + "/d.json"));
}

TEST_CASE("cafes design: infeasible is exit 1 naming the constraint", "[design][cli]") {
  const std::string dir = temp_dir();
  json g = json::parse(read_file(source_path("data/greenhouses/tunnel-4x2.json")));
  g["limits"]["max_sag_m"] = 0.0005;
  write_file(dir + "/g.json", g.dump());
  const auto r = run_cafes({"design", dir + "/g.json", "-o", dir + "/d.json"});
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("worst_sag cannot be met") != std::string::npos);
  const json d = json::parse(read_file(dir + "/d.json"));
  CHECK(d["status"] == "infeasible");
  CHECK(d["infeasible"]["constraint"] == "worst_sag");
}

TEST_CASE("cafes design: bad input is exit 2 with the JSON path, no output file", "[design][cli]") {
  const std::string dir = temp_dir();
  json g = json::parse(read_file(source_path("data/greenhouses/venlo-50x12.json")));
  g["cable"]["EA_N"] = -5;
  write_file(dir + "/g.json", g.dump());
  const auto r = run_cafes({"design", dir + "/g.json", "-o", dir + "/d.json", "--svg", dir + "/d.svg"});
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("$.cable.EA_N") != std::string::npos);
  CHECK_FALSE(file_exists(dir + "/d.json"));
  CHECK_FALSE(file_exists(dir + "/d.svg"));
  const auto bad_opt = run_cafes({"design", source_path("data/greenhouses/tunnel-4x2.json"), "--placement", "nowhere"});
  CHECK(bad_opt.exit_code == 2);
}
