#include <catch2/catch.hpp>

#include <filesystem>

#include "cafes/core/error.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/scenario_cases.hpp"

using namespace cafes;
using cafes::test::base_scenario;

namespace {
Scenario load(const nlohmann::json& j) {
  const std::string dir = cafes::test::temp_dir();
  const std::string path = dir + "/s.json";
  cafes::test::write_file(path, j.dump(1));
  Scenario s = load_scenario_file(path);
  std::filesystem::remove_all(dir);
  return s;
}
}  // namespace

TEST_CASE("the base scenario loads into typed, sorted structs", "[scenario]") {
  nlohmann::json j = base_scenario();
  // list the CAFEs out of order: the loader sorts them left to right, keeping ids
  std::swap(j["cafes"][0], j["cafes"][2]);
  const Scenario s = load(j);
  REQUIRE(s.cafes.size() == 3);
  CHECK(s.cafes[0].id == "A");
  CHECK(s.cafes[1].id == "B");
  CHECK(s.cafes[2].id == "C");
  CHECK(s.cafes[2].has_zone);
  CHECK(s.cafes[2].zone_min_m == 0.8);
  CHECK(!s.cafes[0].has_zone);
  CHECK(s.cafes[0].zone_min_m == s.rig.travel_min_m);
  CHECK(s.cafes[0].zone_max_m == s.rig.travel_max_m);
  REQUIRE(s.tasks.size() == 6);
  CHECK(s.tasks[0].cafes == std::vector<int>{0});
  CHECK(s.tasks[0].crew == 1);
  CHECK(s.tasks[1].after == std::vector<int>{0});
  CHECK(s.tasks[1].cafes.empty());
  CHECK(s.tasks[2].crew == 2);
  CHECK(s.tasks[2].cafes == std::vector<int>{0, 1});
  CHECK(s.tasks[3].kind == TaskKind::carry);
  CHECK(s.tasks[3].crew == 2);
  CHECK(s.tasks[3].cafes.empty());
  CHECK(s.tasks[3].to_m == 0.7);
  CHECK(s.tasks[3].place_duration_s == 2);  // defaults to duration_s
  CHECK(s.tasks[4].kind == TaskKind::mirror);
  CHECK(s.tasks[4].position_m == 0.5);
  CHECK(s.tasks[4].from_separation_m == 0.2);
  CHECK(s.tasks[4].duration_s == 0);
  CHECK(s.tasks[5].due_s.value() == 300);
  CHECK(!s.tasks[0].due_s);
  CHECK(s.options.seed == 3);
  CHECK(s.options.time_limit_s == 1);
  CHECK(s.name == "base");
  CHECK(s.cafe_index("C") == 2);
  CHECK(s.task_index("t4") == 4);
  CHECK(s.task_index("zz") == -1);
  // half bodies + min_gap of the lab rig (0.02 m)
  CHECK(s.required_distance_m(0, 1) == Approx(0.14));
  CHECK(Scenario::member_offset_m(0, 3, 0.3) == Approx(-0.3));
  CHECK(Scenario::member_offset_m(1, 2, 0.3) == Approx(0.15));
}

TEST_CASE("crew members given in any order are stored left to right", "[scenario]") {
  nlohmann::json j = base_scenario();
  j["tasks"][2]["cafes"] = {"B", "A"};
  const Scenario s = load(j);
  CHECK(s.tasks[2].cafes == std::vector<int>{0, 1});
}

TEST_CASE("a rig given by a path relative to the scenario file", "[scenario]") {
  const Scenario s = load_scenario_file(cafes::test::source_path("data/scenarios/mixed-mode-lab.json"));
  CHECK(s.rig.span_m == 1.5);
  CHECK(s.rig.name == "epfl-1.5m");
}

TEST_CASE("a clamp described only by its timing is not force-checked", "[scenario]") {
  // benchmark translations run at 1 m/s with a timing-only clamp block
  nlohmann::json j = base_scenario();
  j["rig"]["drive"]["speed_mps"] = 1.0;
  j["tasks"][5].erase("due_s");
  nlohmann::json with_contact = j;
  j["rig"]["clamp"] = {{"switch_time_s", 0.0}, {"engage_delay_s", 0.0}};
  CHECK_NOTHROW(load(j));
  // the lab clamp (23.9 N of holding force) cannot accelerate 1.4 kg to 1 m/s in 0.05 s (28 N)
  CHECK_THROWS_AS(load(with_contact), InputError);
}

TEST_CASE("every bad scenario is refused with its JSON path and reason", "[scenario]") {
  for (const auto& c : cafes::test::bad_scenario_cases()) {
    INFO(c.name);
    nlohmann::json j = base_scenario();
    c.mutate(j);
    if (c.exit_code == 2) {
      try {
        load(j);
        FAIL("accepted: " << c.name);
      } catch (const InputError& e) {
        INFO(e.what());
        CHECK(e.where().find(c.where) != std::string::npos);
        CHECK(std::string(e.what()).find(c.reason) != std::string::npos);
      }
    } else {
      try {
        load(j);
        FAIL("accepted: " << c.name);
      } catch (const Infeasible& e) {
        INFO(e.what());
        CHECK(std::string(e.what()).find(c.reason) != std::string::npos);
      }
    }
  }
}

TEST_CASE("the cycle in `after` is named", "[scenario]") {
  nlohmann::json j = base_scenario();
  j["tasks"][0]["after"] = {"t5"};
  j["tasks"][5]["after"] = {"t1"};
  try {
    load(j);
    FAIL("accepted a cycle");
  } catch (const InputError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find("\"t0\"") != std::string::npos);
    CHECK(what.find("\"t1\"") != std::string::npos);
    CHECK(what.find("\"t5\"") != std::string::npos);
    CHECK(what.find("\"t2\"") == std::string::npos);
  }
}

TEST_CASE("every bundled scenario loads", "[scenario]") {
  const auto dir = std::filesystem::path(cafes::test::source_path("data/scenarios"));
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    INFO(entry.path().string());
    const Scenario s = load_scenario_file(entry.path().string());
    CHECK(!s.tasks.empty());
    ++n;
  }
  CHECK(n >= 4);
}
