// The house planner on greenhouses and task lists the code has not seen (seeded): every
// line's schedule verifies against the scenario the output carries, every task is
// planned exactly once or unassigned for a reason that is true, every planned task is
// within the arm reach of the CAFEs that do it, and the result does not depend on --jobs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/core/splitmix64.hpp"
#include "cafes/planner/design/design.hpp"
#include "cafes/planner/design/report.hpp"
#include "cafes/planner/house/assign.hpp"
#include "cafes/planner/house/house_report.hpp"
#include "cafes/planner/house/plan_house.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/cli_util.hpp"

using nlohmann::json;

namespace {

/// A greenhouse of random size with two or three beds (one cut by an obstacle).
json random_greenhouse(cafes::SplitMix64& rng) {
  json g = json::parse(cafes::test::read_file(cafes::test::source_path("data/greenhouses/tunnel-4x2.json")));
  const double L = rng.uniform(10, 18), W = rng.uniform(3.5, 5.5);
  g["name"] = "unseen";
  g["length_m"] = L;
  g["width_m"] = W;
  g["beds"] = json::array();
  double y = rng.uniform(0.2, 0.6);
  for (int b = 0; b < 3 && y + 0.6 < W - 0.2; ++b) {
    const double h = rng.uniform(0.6, 1.1);
    g["beds"].push_back({{"id", "bed-" + std::to_string(b)},
                         {"polygon_m", {{0.5, y}, {L - 0.5, y}, {L - 0.5, std::min(y + h, W - 0.1)}, {0.5, std::min(y + h, W - 0.1)}}}});
    y += h + rng.uniform(0.6, 1.2);
  }
  const double ox = rng.uniform(3, L - 4);
  g["obstacles"] = {{{"id", "heater"}, {"polygon_m", {{ox, 0.1}, {ox + 1, 0.1}, {ox + 1, 1.4}, {ox, 1.4}}}}};
  g["posts_x_m"] = json::array();
  for (int k = 0; k <= 4; ++k) g["posts_x_m"].push_back(L * k / 4);
  g["work"] = {{"tasks_per_m2_per_day", 6}, {"task_duration_s", 30}, {"shift_s", 3600}};
  g["limits"]["max_sag_m"] = 0.02;
  return g;
}

/// Random tasks anywhere in the house (some beyond every line's reach), a tenth of
/// them cooperative, some with time windows.
json random_tasks(cafes::SplitMix64& rng, const json& g, int n) {
  json tasks = json::array();
  for (int k = 0; k < n; ++k) {
    json t = {{"id", "t" + std::to_string(k)},
              {"x_m", rng.uniform(0, g["length_m"].get<double>())},
              {"y_m", rng.uniform(0, g["width_m"].get<double>())},
              {"duration_s", rng.in(5, 40)}};
    if (rng.chance(0.1)) {
      t["crew"] = 2;
      t["separation_m"] = 0.3;
    }
    if (rng.chance(0.1)) {
      t["release_s"] = rng.in(0, 600);
      t["due_s"] = t["release_s"].get<int>() + t["duration_s"].get<int>() + 20000;
    }
    tasks.push_back(t);
  }
  return tasks;
}

struct Case {
  cafes::HouseTasks house;
  json doc;  ///< the house task list as a document
};

Case random_case(std::uint64_t seed, int n_tasks) {
  cafes::SplitMix64 rng{seed};
  const json g = random_greenhouse(rng);
  const cafes::Greenhouse gh = cafes::greenhouse_from_json(cafes::JsonView(g, "g"));
  const cafes::DesignResult d = cafes::design_greenhouse(gh);
  REQUIRE(d.feasible);
  Case c;
  c.doc = {{"format", "cafes.house-tasks/1"},
           {"name", "day-" + std::to_string(seed)},
           {"greenhouse", g},
           {"design", cafes::design_to_json(gh, d)},
           {"tasks", random_tasks(rng, g, n_tasks)},
           {"options", {{"time_limit_s", 60}, {"effort", 0.2}, {"seed", 3}}}};
  c.house = cafes::house_tasks_from_json(cafes::JsonView(c.doc, "day.json"));
  return c;
}

/// The least arm reach any placement of the task's crew on a line at `y_line` needs:
/// a dense scan of the crew centre over the travel range (independent of the assignment).
double least_reach(double lo, double hi, double y_line, const cafes::HouseTask& t) {
  const double half = 0.5 * (t.crew - 1) * t.separation_m;
  if (hi - lo < 2 * half) return INFINITY;
  double best = INFINITY;
  for (int k = 0; k <= 4000; ++k) {
    const double c = lo + half + (hi - lo - 2 * half) * k / 4000.0;
    double worst = 0;
    for (int i = 0; i < t.crew; ++i) {
      const double x = c + (i - 0.5 * (t.crew - 1)) * t.separation_m;
      worst = std::max(worst, std::hypot(x - t.x_m, t.y_m - y_line));
    }
    best = std::min(best, worst);
  }
  return best;
}

}  // namespace

TEST_CASE("plan-house on unseen houses: verified lines, every task once or truly unassigned, all within reach",
          "[house]") {
  const std::uint64_t seed = GENERATE(101, 102, 103);
  Case c = random_case(seed, 260);
  const cafes::HouseTasks& h = c.house;
  const cafes::Greenhouse& g = h.greenhouse;
  const cafes::HousePlan plan = cafes::plan_house(h, {2, std::nullopt});
  const json out = cafes::house_schedule_to_json(h, plan);
  const double lo = g.cafe.length_m / 2, hi = g.length_m - g.cafe.length_m / 2;

  std::map<std::string, int> done;  // task id → times planned (distinct per line)
  std::map<std::string, const cafes::HouseTask*> by_id;
  for (const auto& t : h.tasks) by_id[t.id] = &t;
  for (const json& line : out["lines"]) {
    INFO("line " << line["line"]);
    REQUIRE(line["status"] != "rejected");
    REQUIRE(!line["schedule"].is_null());
    // The schedule verifies against the scenario the output carries.
    const cafes::Scenario sc = cafes::scenario_from_json(cafes::JsonView(line["scenario"], "out"));
    const cafes::Schedule s = cafes::schedule_from_json(cafes::JsonView(line["schedule"], "out"));
    CHECK(cafes::verify_schedule(sc, s).empty());
    CHECK(s.makespan_s <= out["makespan_s"].get<double>());
    // Every member of every task stands within arm reach of its plant.
    const double y_line = line["y_m"];
    std::set<std::string> here;
    for (const auto& cafe : s.cafes) {
      for (const auto& st : cafe.tasks) {
        const cafes::HouseTask& t = *by_id.at(st.task);
        CHECK(std::hypot(st.position_m - t.x_m, t.y_m - y_line) <= g.cafe.reach_m + 1e-9);
        here.insert(st.task);
      }
    }
    CHECK(here.size() == line["tasks"].get<std::size_t>());
    for (const auto& id : here) ++done[id];
  }
  std::set<std::string> unassigned;
  for (const json& u : out["unassigned"]) {
    const std::string id = u["task"];
    unassigned.insert(id);
    const cafes::HouseTask& t = *by_id.at(id);
    // True: no line with enough CAFEs has a placement of the crew within reach.
    double best = INFINITY;
    int nearest = -1;
    for (std::size_t li = 0; li < h.design.lines.size(); ++li) {
      if (h.design.lines[li].cafes < t.crew) continue;
      const double r = least_reach(lo, hi, h.design.lines[li].y_m, t);
      if (r < best) best = r, nearest = static_cast<int>(li);
    }
    INFO(id << ": " << u["reason"]);
    CHECK(best > g.cafe.reach_m);
    if (nearest >= 0) CHECK(u["reason"].get<std::string>().find("line " + std::to_string(nearest)) != std::string::npos);
  }
  for (const auto& t : h.tasks) {
    INFO(t.id);
    CHECK(done[t.id] + static_cast<int>(unassigned.count(t.id)) == 1);
  }
  CHECK(!unassigned.empty());  // the generator puts some plants out of reach
  CHECK(out["tasks"]["planned"].get<std::size_t>() + unassigned.size() == h.tasks.size());
  CHECK(out["status"] == "incomplete");
}

TEST_CASE("plan-house: the same bytes with 1 and 2 planning threads", "[house]") {
  Case c = random_case(7, 150);
  const json one = cafes::house_schedule_to_json(c.house, cafes::plan_house(c.house, {1, std::nullopt}));
  const json two = cafes::house_schedule_to_json(c.house, cafes::plan_house(c.house, {2, std::nullopt}));
  CHECK(one.dump() == two.dump());
}

TEST_CASE("assignment: tasks two lines reach go to the one with less work per CAFE", "[house]") {
  // Two lines 1 m apart with 0.6 m reach: the band 0.4 m wide between them is shared.
  std::vector<cafes::LineReach> lines = {{1.0, 1, 0.06, 9.94, 0.6}, {2.0, 3, 0.06, 9.94, 0.6}};
  std::vector<cafes::HouseTask> tasks;
  for (int k = 0; k < 40; ++k) {
    cafes::HouseTask t;
    t.id = "s" + std::to_string(k);
    t.x_m = 0.2 + 0.2 * k;
    t.y_m = 1.5;  // both lines reach it
    t.duration_s = 10;
    tasks.push_back(t);
  }
  const cafes::Assignment a = cafes::assign_tasks(lines, tasks);
  REQUIRE(a.unassigned.empty());
  // Balanced per CAFE: 400 s of work split 1 : 3.
  CHECK(a.work_s[0] == Approx(100).margin(10));
  CHECK(a.work_s[1] == Approx(300).margin(10));
  // A crew of 2 goes to the line with enough CAFEs, a plant 0.7 m from both nowhere.
  cafes::HouseTask crew = tasks[0];
  crew.id = "crew";
  crew.crew = 2;
  crew.separation_m = 0.3;
  cafes::HouseTask far = tasks[0];
  far.id = "far";
  far.y_m = 2.7;
  const cafes::Assignment b = cafes::assign_tasks(lines, {crew, far});
  CHECK(b.line[0] == 1);
  REQUIRE(b.unassigned.size() == 1);
  CHECK(b.unassigned[0].task == 1);
  CHECK(b.unassigned[0].reason.find("line 1") != std::string::npos);
}

TEST_CASE("a design read back is the design written: every key of cafes.design/3 read", "[house][design]") {
  const std::string path = cafes::test::source_path("data/designs/venlo-50x12.json");
  const json doc = json::parse(cafes::test::read_file(path));
  const json gj = json::parse(cafes::test::read_file(cafes::test::source_path("data/greenhouses/venlo-50x12.json")));
  const cafes::Greenhouse g = cafes::greenhouse_from_json(cafes::JsonView(gj, "venlo-50x12.json"));
  const cafes::DesignResult d = cafes::design_from_json(cafes::JsonView(doc, path));
  json back = cafes::design_to_json(g, d);
  back["generator"] = doc["generator"];  // the program's version, not the design's
  CHECK(back == doc);
}
