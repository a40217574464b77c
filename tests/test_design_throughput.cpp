// The design's throughput by the real planner: the CAFE count a design reports is one
// the motion planner meets in the shift; the representative day it plans is drawn over
// the bed area the line serves.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/core/splitmix64.hpp"
#include "cafes/planner/design/coverage.hpp"
#include "cafes/planner/design/design.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "cafes/planner/design/line_scenario.hpp"
#include "cafes/planner/design/throughput.hpp"
#include "tests/support/cli_util.hpp"

using nlohmann::json;

namespace {

json load(const std::string& name) {
  return json::parse(cafes::test::read_file(cafes::test::source_path("data/greenhouses/" + name + ".json")));
}

cafes::Greenhouse house(const json& j) { return cafes::greenhouse_from_json(cafes::JsonView(j, "test")); }

/// The line's representative day planned again, from the design alone, with `cafes` CAFEs.
cafes::LinePlan replan(const cafes::Greenhouse& g, const cafes::DesignResult& d, std::size_t li, int cafes) {
  cafes::BedGeometry geo(g);
  std::vector<double> ys;
  for (const auto& l : d.lines) ys.push_back(l.y_m);
  const auto cov = geo.coverage(ys, g.cafe.reach_m, g.cafe.length_m / 2, g.length_m - g.cafe.length_m / 2);
  const auto day = cafes::representative_day(g, cov.assigned_regions[li], d.lines[li].tasks_per_day,
                                             cafes::day_seed(g.seed, li));
  const cafes::LineSetup setup{"replan", d.lines[li].pretension_N, d.lines[li].supports_m, cafes};
  const cafes::PlanOptions po = cafes::day_plan_options(g.seed);
  return cafes::plan_line(cafes::line_scenario_json(g, setup, day, po.time_limit_s, g.seed), po);
}

}  // namespace

TEST_CASE("throughput: the planner adds the CAFE the closed form misses (three 1000 s tasks, 1600 s shift)",
          "[design][throughput]") {
  json j = load("tunnel-4x2");
  const double area = 3.4 * 1.0;
  j["work"] = {{"tasks_per_m2_per_day", 3 / area}, {"task_duration_s", 1000}, {"shift_s", 1600}};
  const cafes::Greenhouse g = house(j);
  const cafes::DesignResult d = cafes::design_greenhouse(g);
  REQUIRE(d.feasible);
  REQUIRE(d.lines.size() == 1);
  const cafes::LineDesign& l = d.lines[0];
  // The closed form: 3·(1000 + 0.6) + 2·3.88/0.105 = 3076 s of work for 1600 s shifts → 2 CAFEs.
  CHECK(l.min_cafes == 2);
  // Whole tasks: with 2 CAFEs one does two tasks, 2000 s > 1600 s, whatever the schedule.
  CHECK(l.cafes == 3);
  CHECK(l.cafes_added == 1);
  CHECK(l.day.tasks == 3);
  CHECK(l.day.makespan_s <= 1600);
  CHECK(l.day.makespan_s >= 1000);
  bool marked = false;
  for (const auto& row : l.trade_off) {
    if (row.cafes == 2) {
      CHECK_FALSE(row.feasible);
      marked = marked || row.status.find("misses the shift") != std::string::npos;
    }
  }
  CHECK(marked);
  const auto throughput = std::find_if(d.constraints.begin(), d.constraints.end(),
                                       [](const auto& c) { return c.name == "line[0].throughput"; });
  REQUIRE(throughput != d.constraints.end());
  CHECK(throughput->value == Approx(l.day.makespan_s));
  CHECK(throughput->binding);
  // Planned again from the design alone: 3 CAFEs fit the shift and verify, 2 do not.
  const cafes::LinePlan three = replan(g, d, 0, 3);
  REQUIRE(three.verified());
  CHECK(three.schedule->makespan_s <= 1600);
  const cafes::LinePlan two = replan(g, d, 0, 2);
  REQUIRE(two.verified());
  CHECK(two.schedule->makespan_s >= 2000);
}

TEST_CASE("throughput: on an unseen house every line's CAFE count meets the shift by the planner",
          "[design][throughput]") {
  const std::uint64_t seed = GENERATE(11, 12);
  cafes::SplitMix64 rng{seed};
  json j = load("tunnel-4x2");
  const double L = rng.uniform(8, 16), W = rng.uniform(2.5, 4);
  j["name"] = "unseen-" + std::to_string(seed);
  j["length_m"] = L;
  j["width_m"] = W;
  j["beds"] = {{{"id", "a"}, {"polygon_m", {{0.5, 0.4}, {L - 0.5, 0.4}, {L - 0.5, 1.3}, {0.5, 1.3}}}},
               {{"id", "b"}, {"polygon_m", {{1, 1.8}, {L - 1, 1.8}, {L - 1, W - 0.3}, {1, W - 0.3}}}}};
  j["posts_x_m"] = json::array();
  for (double x = 0; x <= L + 1e-9; x += L / 4) j["posts_x_m"].push_back(std::min(x, L));
  j["work"] = {{"tasks_per_m2_per_day", rng.uniform(10, 25)}, {"task_duration_s", rng.uniform(20, 40)},
               {"shift_s", 3600}};
  j["limits"]["max_sag_m"] = 0.02;
  j["options"] = {{"seed", seed}};
  const cafes::Greenhouse g = house(j);
  const cafes::DesignResult d = cafes::design_greenhouse(g);
  REQUIRE(d.feasible);
  for (std::size_t li = 0; li < d.lines.size(); ++li) {
    INFO("line " << li);
    const cafes::LineDesign& l = d.lines[li];
    CHECK(l.day.tasks == std::llround(l.tasks_per_day));
    CHECK(l.day.makespan_s <= g.work.shift_s);
    const cafes::LinePlan p = replan(g, d, li, l.cafes);
    REQUIRE(p.verified());
    CHECK(p.schedule->makespan_s == Approx(l.day.makespan_s));
    CHECK(p.schedule->makespan_s <= g.work.shift_s);
    if (l.cafes_added > 0) CHECK(replan(g, d, li, l.cafes - 1).schedule->makespan_s > g.work.shift_s);
  }
}

TEST_CASE("representative day: as many tasks as the area asks, drawn over the served bed area only",
          "[design][throughput]") {
  // The Venlo house's line 3 serves bed 4, which the heater cuts at 23..27 m.
  const cafes::Greenhouse g = cafes::load_greenhouse_file(cafes::test::source_path("data/greenhouses/venlo-50x12.json"));
  cafes::BedGeometry geo(g);
  const std::vector<double> ys = {1, 3, 5, 7, 9, 11};
  const auto cov = geo.coverage(ys, g.cafe.reach_m, 0.06, 49.94);
  const auto day = cafes::representative_day(g, cov.assigned_regions[3], 2000, 7);
  REQUIRE(day.size() == 2000);
  int left = 0;
  for (const auto& t : day) {
    CHECK_FALSE((t.x_m > 23 && t.x_m < 27));
    CHECK(t.x_m >= 1);
    CHECK(t.x_m <= 49);
    CHECK(t.duration_s == g.work.task_duration_s);
    left += t.x_m < 23 ? 1 : 0;
  }
  // Uniform over the area: 22 of the 44 m of bed lie left of the heater (binomial sd ≈ 22 tasks).
  CHECK(left == Approx(1000).margin(90));
  // The same seed gives the same day, another seed another.
  const auto again = cafes::representative_day(g, cov.assigned_regions[3], 2000, 7);
  CHECK(again.front().x_m == day.front().x_m);
  CHECK(cafes::representative_day(g, cov.assigned_regions[3], 2000, 8).front().x_m != day.front().x_m);
}

TEST_CASE("triangulate: the triangles cover a region with a hole exactly", "[design][throughput]") {
  const cafes::PlanRegion ring_with_hole = {{{0, 0}, {4, 0}, {4, 3}, {0, 3}}, {{1, 1}, {1, 2}, {3, 2}, {3, 1}}};
  const auto tri = cafes::triangulate({ring_with_hole});
  double area = 0;
  for (const auto& t : tri) {
    const auto& [a, b, c] = t;
    area += std::abs((b.first - a.first) * (c.second - a.second) - (c.first - a.first) * (b.second - a.second)) / 2;
    const double cx = (a.first + b.first + c.first) / 3, cy = (a.second + b.second + c.second) / 3;
    CHECK_FALSE((cx > 1 && cx < 3 && cy > 1 && cy < 2));  // nothing inside the hole
  }
  CHECK(area == Approx(12 - 2));
}
