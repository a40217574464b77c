// Work limits of the design: requests beyond them are refused before the work with the
// limit named; extreme but well-formed requests within them get a real answer quickly.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/planner/design/design.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "tests/support/cli_util.hpp"

using nlohmann::json;

namespace {

json tunnel() {
  return json::parse(cafes::test::read_file(cafes::test::source_path("data/greenhouses/tunnel-4x2.json")));
}

/// The message of the InputError that loading and designing `j` throws ("" if none).
std::string refusal(const json& j) {
  try {
    cafes::design_greenhouse(cafes::greenhouse_from_json(cafes::JsonView(j, "g.json")));
  } catch (const cafes::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("design limits: beyond a limit is an input error naming it and the JSON path", "[design][limits]") {
  struct Case {
    const char* what;
    std::function<void(json&)> mutate;
    const char* path;
    const char* limit;
  };
  const std::vector<Case> cases = {
      {"a tiny reach needs countless lines", [](json& j) { j["cafe"]["reach_m"] = 1e-308; }, "$.cafe.reach_m",
       "design.lines"},
      {"a line of 4,000 km", [](json& j) {
         j["length_m"] = 4e6;
         j["posts_x_m"] = {0, 2, 4};
       }, "$.length_m", "design.length_m"},
      {"more posts than the limit", [](json& j) {
         j["posts_x_m"] = json::array();
         for (int i = 0; i <= 1000; ++i) j["posts_x_m"].push_back(4.0 * i / 1000);
       }, "$.posts_x_m", "design.posts"},
      {"work density beyond any crop", [](json& j) { j["work"]["tasks_per_m2_per_day"] = 1e308; },
       "$.work.tasks_per_m2_per_day", "design.tasks_per_m2_per_day"},
      {"a fixed CAFE count beyond the limit", [](json& j) { j["options"] = {{"cafes_per_line", 5000}}; },
       "$.options.cafes_per_line", "design.cafes_per_line"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    json j = tunnel();
    c.mutate(j);
    const std::string msg = refusal(j);
    CHECK(msg.find(c.path) != std::string::npos);
    CHECK(msg.find(c.limit) != std::string::npos);
  }
}

TEST_CASE("design limits: more CAFEs needed than the limit allows, though they fit, is refused", "[design][limits]") {
  json j = tunnel();
  j["length_m"] = 10000;
  j["beds"] = {{{"id", "bed"}, {"polygon_m", {{1, 0.7}, {9999, 0.7}, {9999, 1.7}, {1, 1.7}}}}};
  j["posts_x_m"] = {0, 10000};
  j["work"]["tasks_per_m2_per_day"] = 100;  // 1e6 tasks: about 8,500 CAFEs of the 71,000 that fit
  const std::string msg = refusal(j);
  CHECK(msg.find("design.cafes_per_line") != std::string::npos);
  CHECK(msg.find("line 0") != std::string::npos);
}

TEST_CASE("design limits: more work than fits on the line is an infeasible answer with the numbers", "[design][limits]") {
  json j = tunnel();
  j["work"]["tasks_per_m2_per_day"] = 1e6;  // the overflow: 3.4 million tasks on a 4 m line
  const cafes::DesignResult d = cafes::design_greenhouse(cafes::greenhouse_from_json(cafes::JsonView(j, "g.json")));
  CHECK_FALSE(d.feasible);
  CHECK(d.failed_constraint == "throughput");
  CHECK(d.reason.find("only 28 fit") != std::string::npos);  // (3.94 − 0.12)/0.14 + 1
  REQUIRE(d.lines.size() == 1);
  CHECK(d.lines[0].min_cafes > 1e4);  // no int wrapped round to a small count
}
