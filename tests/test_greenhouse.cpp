#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "tests/support/cli_util.hpp"

using cafes::test::source_path;
using nlohmann::json;

namespace {

json venlo() { return json::parse(cafes::test::read_file(source_path("data/greenhouses/venlo-50x12.json"))); }

/// The InputError's `where` for a modified document ("" when it loads).
std::string error_where(const json& doc) {
  try {
    cafes::greenhouse_from_json(cafes::JsonView(doc, "gh.json"));
  } catch (const cafes::InputError& e) {
    return e.where();
  }
  return "";
}

}  // namespace

TEST_CASE("the bundled greenhouses load", "[greenhouse]") {
  for (const char* name : {"tunnel-4x2", "venlo-50x12", "open-field-100m"}) {
    const auto g = cafes::load_greenhouse_file(source_path(std::string("data/greenhouses/") + name + ".json"));
    CHECK(g.name == name);
    CHECK(!g.beds.empty());
    CHECK(g.posts_x_m.front() == 0.0);
    CHECK(g.posts_x_m.back() == g.length_m);
  }
  const auto g = cafes::load_greenhouse_file(source_path("data/greenhouses/venlo-50x12.json"));
  CHECK(g.length_m == 50);
  CHECK(g.beds.size() == 6);
  CHECK(g.obstacles.size() == 2);
  CHECK(g.cable.count == 6);
  CHECK(g.limits.max_sag_m == 0.02);
  CHECK(g.placement == cafes::Placement::worst);
}

TEST_CASE("clockwise polygons are stored counter-clockwise", "[greenhouse]") {
  json doc = venlo();
  doc["beds"][0]["polygon_m"] = {{1, 0.5}, {1, 1.5}, {49, 1.5}, {49, 0.5}};
  const auto g = cafes::greenhouse_from_json(cafes::JsonView(doc, "gh.json"));
  const auto& v = g.beds[0].vertices_m;
  double a = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    a += v[i].first * v[(i + 1) % v.size()].second - v[(i + 1) % v.size()].first * v[i].second;
  }
  CHECK(a / 2 == Approx(48.0));
}

TEST_CASE("bad greenhouses name the JSON path", "[greenhouse]") {
  {
    json d = venlo();
    d["format"] = "cafes.rig/1";
    CHECK(error_where(d) == "gh.json: $.format");
  }
  {
    json d = venlo();
    d.erase("length_m");
    CHECK(error_where(d) == "gh.json: $.length_m");
  }
  {
    json d = venlo();
    d["cafe"]["mass_kg"] = -1.4;
    CHECK(error_where(d) == "gh.json: $.cafe.mass_kg");
  }
  {
    // the checks every command makes on a load: no clamp holds 1e308 kg (nor 40 kg: 84 N > 23.9 N)
    json d = venlo();
    d["cafe"]["payload_kg"] = 1e308;
    CHECK(error_where(d) == "gh.json: $.cafe.payload_kg");
    d["cafe"]["payload_kg"] = 0;
    d["cafe"]["mass_kg"] = 40;
    CHECK(error_where(d) == "gh.json: $.cafe.mass_kg");
  }
  {
    json d = venlo();
    d["beds"][2]["polygon_m"][1] = {60, 4.5};  // outside the 50 m house
    CHECK(error_where(d) == "gh.json: $.beds[2].polygon_m[1]");
  }
  {
    json d = venlo();
    d["beds"][0]["polygon_m"] = {{1, 0.5}, {49, 1.5}, {49, 0.5}, {1, 1.5}};  // bow tie
    CHECK(error_where(d) == "gh.json: $.beds[0].polygon_m");
  }
  {
    json d = venlo();
    d["beds"][1]["polygon_m"] = {{1, 0.5}, {2, 0.5}};
    CHECK(error_where(d) == "gh.json: $.beds[1].polygon_m");
  }
  {
    json d = venlo();
    d["obstacles"][0]["id"] = "bed-3";
    CHECK(error_where(d) == "gh.json: $.obstacles[0].id");
  }
  {
    json d = venlo();
    d["posts_x_m"] = {0, 10, 5, 50};
    CHECK(error_where(d) == "gh.json: $.posts_x_m[2]");
  }
  {
    json d = venlo();
    d["drive"]["speed_mps"] = 0;
    CHECK(error_where(d) == "gh.json: $.drive.speed_mps");
  }
  {
    json d = venlo();
    d["limits"]["safety_factor"] = 0.5;
    CHECK(error_where(d) == "gh.json: $.limits.safety_factor");
  }
  {
    json d = venlo();
    d["cable"]["count"] = 2.5;
    CHECK(error_where(d) == "gh.json: $.cable.count");
  }
  {
    json d = venlo();
    d["options"] = {{"placement", "clustered"}};
    CHECK(error_where(d) == "gh.json: $.options.placement");
  }
  {
    json d = venlo();
    d["limits"]["max_sag_m"] = "NaN";
    CHECK(error_where(d) == "gh.json: $.limits.max_sag_m");
  }
  {
    json d = venlo();
    d["options"] = {{"lines_y_m", {1.0, 13.0}}};
    CHECK(error_where(d) == "gh.json: $.options.lines_y_m[1]");
  }
  {
    json d = venlo();
    d["options"] = {{"cafes_per_line", 0}};
    CHECK(error_where(d) == "gh.json: $.options.cafes_per_line");
  }
  {
    json d = venlo();
    d["cafe"]["length_m"] = 60;
    CHECK(error_where(d) == "gh.json: $.cafe.length_m");
  }
}
