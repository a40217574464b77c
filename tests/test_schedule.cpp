#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <map>
#include <tuple>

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
  CHECK(s.makespan_s == Approx(p.makespan_s).margin(1e-6));  // on the 1 µs grid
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
  CHECK(a.tasks[0].sag_m == Approx(direct.sag_m[0]).margin(5e-7));  // on the 1 µm grid
  CHECK(a.tasks[0].sag_m > 0);
  // during the carry each member holds half of the 0.4 kg crate
  const double tp = a.tasks[3].start_s;
  const SagResult carry = solve_sag(sc.rig, {{0.35, 1.6}, {0.65, 1.6}});
  CHECK(a.tasks[3].sag_m == Approx(carry.sag_m[0]).margin(5e-7));
  CHECK(b.tasks[3].sag_m == Approx(carry.sag_m[1]).margin(5e-7));
  CHECK(b.tasks[3].start_s == tp);
}

TEST_CASE("schedule JSON has the documented fields and round-trips byte for byte", "[schedule]") {
  const Scenario sc = test::fixture_scenario();
  const Schedule s = build_schedule(sc, test::fixture_plan(sc));
  const nlohmann::json j = schedule_to_json(s);
  CHECK(j["format"] == "cafes.schedule/2");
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
namespace {

/// Every number under a key ending in `_s` (a time) or `_m` (a position or sag) of a
/// schedule document, with its JSON path.
void grid_values(const nlohmann::json& j, const std::string& path, std::vector<std::pair<std::string, double>>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      const bool grid = k.size() > 2 && (k.compare(k.size() - 2, 2, "_s") == 0 || k.compare(k.size() - 2, 2, "_m") == 0);
      if (grid && v.is_number()) out.emplace_back(path + "." + k, v.get<double>());
      grid_values(v, path + "." + k, out);
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) grid_values(j[i], path + "[" + std::to_string(i) + "]", out);
  }
}

/// Digits after the decimal point in the shortest text of x ("2.354762" → 6).
std::size_t decimals(double x) {
  const std::string t = nlohmann::json(x).dump();
  const auto dot = t.find('.');
  return dot == std::string::npos || t.find('e') != std::string::npos ? 0 : t.size() - dot - 1;
}

}  // namespace

TEST_CASE("schedule times are written on the 1 us grid, positions on the 1 um grid, and verify as written",
          "[schedule]") {
  const Scenario sc = test::fixture_scenario();
  const std::string text = schedule_to_json(build_schedule(sc, test::fixture_plan(sc))).dump(1);
  const nlohmann::json j = nlohmann::json::parse(text);
  std::vector<std::pair<std::string, double>> values;
  grid_values(j, "$", values);
  REQUIRE(values.size() > 100);
  for (const auto& [where, x] : values) {
    INFO(where << " = " << nlohmann::json(x).dump());
    CHECK(decimals(x) <= 6);
  }
  // the text as written, read back, is what the verifier accepts
  for (const Violation& v : verify_schedule(sc, schedule_from_json(JsonView(j, "written")))) {
    FAIL_CHECK(v.rule << ": " << v.message);
  }
}

TEST_CASE("every command carries its sequence number, effect time and direction of travel", "[schedule]") {
  const Scenario sc = test::fixture_scenario();
  const nlohmann::json j = schedule_to_json(build_schedule(sc, test::fixture_plan(sc)));
  const auto& events = j["events"];
  REQUIRE(events.size() > 10);
  std::map<std::size_t, nlohmann::json> by_seq;
  for (std::size_t i = 0; i < events.size(); ++i) {
    CHECK(events[i]["seq"] == i + 1);  // the order of events: time, then CAFE
    by_seq[i + 1] = events[i];
  }
  for (const auto& c : j["cafes"]) {
    for (const auto& k : c["commands"]) {
      const nlohmann::json& e = by_seq.at(k["seq"].get<std::size_t>());
      CHECK(e["cafe"] == c["id"]);
      CHECK(e["t_s"] == k["t_s"]);
      CHECK(e["clamp"] == k["clamp"]);
      CHECK(k["effect_s"].get<double>() == Approx(k["t_s"].get<double>() + 0.15).margin(1e-9));
      const int dir = k["clamp"] == "upper" ? 1 : k["clamp"] == "lower" ? -1 : 0;
      CHECK(k["direction"] == dir);
      CHECK(e["direction"] == dir);
    }
  }
  CHECK(!j.contains("start_time"));
  Schedule s = build_schedule(sc, test::fixture_plan(sc));
  s.start_time = "2025-05-01T06:00:00Z";
  const nlohmann::json with = schedule_to_json(s);
  CHECK(with["start_time"] == "2025-05-01T06:00:00Z");
  CHECK(schedule_from_json(JsonView(with, "")).start_time == "2025-05-01T06:00:00Z");
}

TEST_CASE("schedule_from_json refuses command fields that contradict the commands", "[schedule]") {
  const Scenario sc = test::fixture_scenario();
  const nlohmann::json j = schedule_to_json(build_schedule(sc, test::fixture_plan(sc)));
  auto why = [](const nlohmann::json& doc) {
    try {
      schedule_from_json(JsonView(doc, "s.json"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  using Edit = std::function<void(nlohmann::json&)>;
  const std::vector<std::tuple<std::string, Edit, std::string>> cases = {
      {"direction against the clamp", [](nlohmann::json& d) { d["cafes"][0]["commands"][0]["direction"] = -1; },
       "$.cafes[0].commands[0].direction"},
      {"effect time", [](nlohmann::json& d) { d["cafes"][0]["commands"][1]["effect_s"] = 99.0; },
       "$.cafes[0].commands[1].effect_s"},
      {"duplicate seq", [](nlohmann::json& d) { d["cafes"][1]["commands"][0]["seq"] = 1; }, "seq 1 is also at"},
      {"seq against time",
       [](nlohmann::json& d) {
         std::swap(d["cafes"][0]["commands"][0]["seq"], d["cafes"][0]["commands"][2]["seq"]);
       },
       "sequence numbers follow time"},
      {"an event without its command", [](nlohmann::json& d) { d["events"][3]["t_s"] = 1e4; }, "$.events[3]"},
      {"a command missing from events", [](nlohmann::json& d) { d["events"].erase(d["events"].size() - 1); },
       "is missing"},
      {"events out of time order", [](nlohmann::json& d) { std::swap(d["events"][2], d["events"][5]); }, "$.events"},
      {"status", [](nlohmann::json& d) { d["status"] = "great"; }, "$.status"},
      {"start time with an offset", [](nlohmann::json& d) { d["start_time"] = "2025-05-01T08:00:00+02:00"; },
       "UTC"},
      {"start time on no day", [](nlohmann::json& d) { d["start_time"] = "2025-02-29T08:00:00Z"; }, "day 29"},
      {"the previous version", [](nlohmann::json& d) { d["format"] = "cafes.schedule/1"; }, "$.format"},
  };
  for (const auto& [name, edit, want] : cases) {
    INFO(name);
    nlohmann::json bad = j;
    edit(bad);
    const std::string msg = why(bad);
    INFO(msg);
    CHECK(msg.find(want) != std::string::npos);
  }
  // the fields that repeat others are optional in a hand-made schedule
  nlohmann::json lean = j;
  lean.erase("events");
  for (auto& c : lean["cafes"]) {
    for (auto& k : c["commands"]) k.erase("seq"), k.erase("effect_s"), k.erase("direction");
  }
  CHECK(verify_schedule(sc, schedule_from_json(JsonView(lean, "lean"))).empty());
}

TEST_CASE("rounding to the 1 us grid keeps the CAFEs on their planned positions over hundreds of moves",
          "[schedule]") {
  // One fast CAFE (0.5 m/s) visits 300 places with dwells that are no whole number of µs,
  // so every stop and every departure falls at its own fraction of a µs.
  nlohmann::json rig = nlohmann::json::parse(test::read_file(test::source_path("data/rigs/epfl-1.5m.json")));
  rig["drive"]["speed_mps"] = 0.5;
  nlohmann::json tasks = nlohmann::json::array();
  std::vector<double> where, dwell;
  for (int k = 0; k < 300; ++k) {
    const double f = std::fmod(0.6180339887 * (k + 1), 1.0);
    where.push_back(k % 2 == 0 ? 0.2 + 0.3 * f : 0.9 + 0.4 * f);
    dwell.push_back(1.0 / 3.0 + 0.001 * (k % 7) + 1e-7 * k);
    tasks.push_back({{"id", "t" + std::to_string(k)}, {"position_m", where[k]}, {"duration_s", dwell[k]}, {"cafe", "A"}});
  }
  const nlohmann::json doc = {{"format", "cafes.scenario/1"}, {"name", "many-moves"}, {"rig", rig},
                              {"cafes", {{{"id", "A"}, {"position_m", 0.15}}}}, {"tasks", tasks}};
  const Scenario sc = scenario_from_json(JsonView(doc, ""));
  test::Mover a{0.5, sc.rig.clamp.engage_delay_s, 0.15, {}};
  PlanResult p;
  p.status = PlanStatus::feasible;
  double t = sc.rig.clamp.engage_delay_s;
  for (int k = 0; k < 300; ++k) {
    const double arrive = a.move(t, where[k]);
    p.tasks.push_back({{0}, arrive, arrive + dwell[k], 0, 0});
    t = arrive + dwell[k];
  }
  p.commands = {a.cmds};
  p.makespan_s = t;
  p.lower_bound_s = 0;

  // the position each task entry finds the CAFE at, integrating the commands as written
  auto worst_error = [&](const std::vector<ClampCommand>& cmds, const std::vector<double>& starts) {
    double x = 0.15, at = 0, worst = 0;
    int dir = 0;
    std::size_t c = 0;
    for (std::size_t k = 0; k < starts.size(); ++k) {
      for (; c < cmds.size() && cmds[c].t_s + 0.15 <= starts[k]; ++c) {
        x += dir * 0.5 * (cmds[c].t_s + 0.15 - at);
        at = cmds[c].t_s + 0.15;
        dir = direction(cmds[c].clamp);
      }
      worst = std::max(worst, std::abs(x + dir * 0.5 * (starts[k] - at) - where[k]));
    }
    return worst;
  };
  const nlohmann::json written = nlohmann::json::parse(schedule_to_json(build_schedule(sc, p)).dump());
  const Schedule s = schedule_from_json(JsonView(written, "written"));
  std::vector<double> starts;
  for (const ScheduledTask& e : s.cafes[0].tasks) starts.push_back(e.start_s);
  CHECK(worst_error(s.cafes[0].commands, starts) < 1e-6);  // the verifier allows 1 µm
  const std::vector<Violation> vs = verify_schedule(sc, s);
  for (const Violation& v : vs) FAIL_CHECK(v.rule << ": " << v.message);
  // what rounding every time to the nearest µs would have done: the errors add up
  std::vector<ClampCommand> nearest = a.cmds;
  for (ClampCommand& k : nearest) k.t_s = std::nearbyint(k.t_s * 1e6) / 1e6;
  std::vector<double> nearest_starts;
  for (const TaskTiming& tt : p.tasks) nearest_starts.push_back(std::nearbyint(tt.start_s * 1e6) / 1e6);
  CHECK(worst_error(nearest, nearest_starts) > 3e-6);
}
