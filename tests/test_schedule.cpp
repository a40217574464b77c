#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/schedule_fixture.hpp"

using namespace cafes;

TEST_CASE("build_schedule turns a plan into trajectories, task entries and sag", "[schedule]") {
  const Scenario sc = test::fixture_scenario();
  const PlanResult p = test::fixture_plan(sc);
  const Schedule s = build_schedule(sc, p);
  REQUIRE(s.cafes.size() == 2);
  CHECK(s.scenario == "fixture");
  CHECK(s.status == "feasible");
  CHECK(s.makespan_s == p.makespan_s);
  CHECK(s.speed_mps == 0.105);
  CHECK(s.engage_delay_s == 0.15);
  const CafeSchedule& a = s.cafes[0];
  CHECK(a.id == "A");
  CHECK(a.commands.size() == p.commands[0].size());
  // trajectory: starts at the start position, first effect after the engage delay, ends at the makespan
  CHECK(a.trajectory.front().t_s == 0);
  CHECK(a.trajectory.front().position_m == 0.3);
  CHECK(a.trajectory[1].t_s == Approx(0.15));
  CHECK(a.trajectory[1].position_m == Approx(0.3));
  CHECK(position_at(a.trajectory, 0.15 + 0.2 / 0.105) == Approx(0.5));
  CHECK(a.trajectory.back().t_s == Approx(p.makespan_s));
  CHECK(a.trajectory.back().position_m == Approx(0.2));
  // entries: v1, co, cr pick, cr place, mi — sorted by start, each at the CAFE's own position
  REQUIRE(a.tasks.size() == 5);
  CHECK(a.tasks[0].task == "v1");
  CHECK(a.tasks[0].position_m == Approx(0.5));
  CHECK(a.tasks[1].task == "co");
  CHECK(a.tasks[1].position_m == Approx(0.65));
  CHECK(a.tasks[2].phase == "pick");
  CHECK(a.tasks[3].phase == "place");
  CHECK(a.tasks[3].position_m == Approx(0.35));
  CHECK(a.tasks[4].task == "mi");
  CHECK(a.tasks[4].position_m == Approx(0.35));
  CHECK(a.tasks[4].end_position_m == Approx(0.2));
  const CafeSchedule& b = s.cafes[1];
  REQUIRE(b.tasks.size() == 5);
  CHECK(b.tasks[0].task == "v2");
  CHECK(b.tasks[0].position_m == Approx(1.0));
  CHECK(b.tasks[1].position_m == Approx(0.95));
  CHECK(b.tasks[4].end_position_m == Approx(0.8));

  // sag at v1's start: A at 0.5 m with its 0.2 kg payload, B still travelling
  const double t = a.tasks[0].start_s;
  const double xb = position_at(b.trajectory, t);
  const SagResult direct = solve_sag(sc.rig, {{0.5, 1.4 + 0.2}, {xb, 1.4}});
  CHECK(a.tasks[0].sag_m == Approx(direct.sag_m[0]).margin(1e-12));
  CHECK(a.tasks[0].sag_m > 0);
  // during the carry each member holds half of the 0.4 kg crate
  const double tp = a.tasks[3].start_s;
  const SagResult carry = solve_sag(sc.rig, {{0.35, 1.6}, {0.65, 1.6}});
  CHECK(a.tasks[3].sag_m == Approx(carry.sag_m[0]).margin(1e-12));
  CHECK(b.tasks[3].sag_m == Approx(carry.sag_m[1]).margin(1e-12));
  CHECK(b.tasks[3].start_s == tp);
}

TEST_CASE("schedule JSON has the documented fields and round-trips byte for byte", "[schedule]") {
  const Scenario sc = test::fixture_scenario();
  const Schedule s = build_schedule(sc, test::fixture_plan(sc));
  const nlohmann::json j = schedule_to_json(s);
  CHECK(j["format"] == "cafes.schedule/1");
  CHECK(j["scenario"] == "fixture");
  CHECK(j["drive"]["speed_mps"] == 0.105);
  CHECK(j["clamp"]["switch_time_s"] == 0.3);
  CHECK(j["cafes"][0]["commands"][0]["clamp"] == "upper");
  CHECK(j["cafes"][0]["tasks"][2]["phase"] == "pick");
  CHECK(!j["cafes"][0]["tasks"][0].contains("phase"));
  CHECK(j["cafes"][0]["tasks"][4].contains("end_position_m"));
  // events: every command of every CAFE, merged in time order
  std::size_t n = 0;
  for (const auto& c : j["cafes"]) n += c["commands"].size();
  REQUIRE(j["events"].size() == n);
  for (std::size_t i = 1; i < n; ++i) CHECK(j["events"][i - 1]["t_s"] <= j["events"][i]["t_s"]);
  CHECK(j["events"][0]["cafe"] == "A");  // A and B both clamp on at 0: ties keep the CAFE order
  CHECK(j["events"][1]["cafe"] == "B");

  const std::string text = j.dump(1);
  const nlohmann::json back = nlohmann::json::parse(text);
  const Schedule s2 = schedule_from_json(JsonView(back, "round-trip"));
  CHECK(schedule_to_json(s2).dump(1) == text);
}

TEST_CASE("schedule_from_json names the path of a malformed field", "[schedule]") {
  const Scenario sc = test::fixture_scenario();
  nlohmann::json j = schedule_to_json(build_schedule(sc, test::fixture_plan(sc)));
  auto where = [](const nlohmann::json& doc) {
    try {
      schedule_from_json(JsonView(doc, "s.json"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  nlohmann::json bad = j;
  bad["cafes"][1]["commands"][2]["clamp"] = "sideways";
  CHECK(where(bad).find("$.cafes[1].commands[2].clamp") != std::string::npos);
  bad = j;
  bad["cafes"][0]["tasks"][1].erase("end_s");
  CHECK(where(bad).find("$.cafes[0].tasks[1].end_s: missing") != std::string::npos);
  bad = j;
  bad["format"] = "cafes.schedule/9";
  CHECK(where(bad).find("$.format") != std::string::npos);
  bad = j;
  bad["cafes"][0]["tasks"][2]["phase"] = "drop";
  CHECK(where(bad).find("phase") != std::string::npos);
  bad = j;
  bad["cafes"][0]["trajectory"][1]["position_m"] = "x";
  CHECK(where(bad).find("$.cafes[0].trajectory[1].position_m") != std::string::npos);
  // a hand-made schedule may leave out sag_m: it is then not checked
  nlohmann::json lean = j;
  for (auto& c : lean["cafes"]) {
    for (auto& e : c["tasks"]) e.erase("sag_m");
  }
  const Schedule s = schedule_from_json(JsonView(lean, "lean"));
  CHECK(std::isnan(s.cafes[0].tasks[0].sag_m));
  CHECK(verify_schedule(sc, s).empty());
}
