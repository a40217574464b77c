#pragma once
// A hand-made plan for a small scenario with every task kind, timed in closed form
// (travel = distance / speed, commands issued one engage delay ahead of their effect),
// shared by the schedule and verifier tests.
#include <cmath>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "tests/support/cli_util.hpp"

namespace cafes::test {

/// Lab rig (0.105 m/s, 0.3 s switch, 0.15 s engage delay, max_clamped 4), A at 0.3 m
/// (zone [0.1, 0.9]), B at 0.8 m (zone [0.5, 1.4]); tasks v1 (A at 0.5, 4 s), v2 (any at
/// 1.0, 3 s, due 60 s), co (A+B at 0.8, sep 0.3, 5 s, after v1 v2), cr (carry A+B 0.8 →
/// 0.5, sep 0.3, 2 s + 2 s, 0.4 kg, after co), mi (mirror A+B about 0.5 from 0.3 to 0.6,
/// after cr).
inline nlohmann::json fixture_scenario_json() {
  nlohmann::json rig = nlohmann::json::parse(read_file(source_path("data/rigs/epfl-1.5m.json")));
  return {{"format", "cafes.scenario/1"},
          {"name", "fixture"},
          {"rig", rig},
          {"cafes",
           {{{"id", "A"}, {"position_m", 0.3}, {"length_m", 0.12}, {"zone_m", {0.1, 0.9}}},
            {{"id", "B"}, {"position_m", 0.8}, {"length_m", 0.12}, {"zone_m", {0.5, 1.4}}}}},
          {"tasks",
           {{{"id", "v1"}, {"position_m", 0.5}, {"duration_s", 4}, {"cafe", "A"}, {"payload_kg", 0.2}},
            {{"id", "v2"}, {"position_m", 1.0}, {"duration_s", 3}, {"due_s", 60}},
            {{"id", "co"},
             {"position_m", 0.8},
             {"duration_s", 5},
             {"cafes", {"A", "B"}},
             {"separation_m", 0.3},
             {"after", {"v1", "v2"}}},
            {{"id", "cr"},
             {"kind", "carry"},
             {"cafes", 2},
             {"position_m", 0.8},
             {"to_m", 0.5},
             {"separation_m", 0.3},
             {"duration_s", 2},
             {"place_duration_s", 2},
             {"payload_kg", 0.4},
             {"after", {"co"}}},
            {{"id", "mi"},
             {"kind", "mirror"},
             {"cafes", {"A", "B"}},
             {"center_m", 0.5},
             {"from_separation_m", 0.3},
             {"to_separation_m", 0.6},
             {"after", {"cr"}}}}}};
}

inline Scenario fixture_scenario() {
  static const nlohmann::json j = fixture_scenario_json();
  return scenario_from_json(JsonView(j, ""));
}

/// Issues the commands of a move that starts (takes effect) at `effect_s`.
struct Mover {
  double v, delay;
  double x;
  std::vector<ClampCommand> cmds;
  /// Returns the arrival time (effect of the stop).
  double move(double effect_s, double target_m) {
    const double d = target_m - x;
    const double travel = std::abs(d) / v;
    cmds.push_back({effect_s - delay, d > 0 ? ClampState::upper : ClampState::lower});
    cmds.push_back({effect_s - delay + travel, ClampState::stationary});
    x = target_m;
    return effect_s + travel;
  }
};

inline PlanResult fixture_plan(const Scenario& sc) {
  const double v = sc.rig.drive.speed_mps, dl = sc.rig.clamp.engage_delay_s;
  Mover a{v, dl, 0.3, {}}, b{v, dl, 0.8, {}};
  PlanResult p;
  p.status = PlanStatus::feasible;
  p.tasks.resize(5);
  // v1: A to 0.5, dwell 4 s
  const double a1 = a.move(dl, 0.5);
  p.tasks[0] = {{0}, a1, a1 + 4, 0, 0};
  // v2: B to 1.0, dwell 3 s
  const double b1 = b.move(dl, 1.0);
  p.tasks[1] = {{1}, b1, b1 + 3, 0, 0};
  // co: A to 0.65 after v1, B to 0.95 after v2
  const double a2 = a.move(a1 + 4, 0.65);
  const double b2 = b.move(b1 + 3 + 0.1, 0.95);
  const double co = std::max(a2, b2);
  p.tasks[2] = {{0, 1}, co, co + 5, 0, 0};
  // cr: pick where they stand (0.8 ± 0.15), move together to 0.5 ± 0.15, place
  const double pick_end = co + 5 + 2;
  const double arrive = a.move(pick_end, 0.35);
  b.move(pick_end, 0.65);
  p.tasks[3] = {{0, 1}, co + 5, arrive + 2, pick_end, arrive};
  // mi: from 0.35 / 0.65 (separation 0.3) to 0.2 / 0.8 (separation 0.6), one on each strand
  const double m0 = arrive + 2;
  const double m1 = a.move(m0, 0.2);
  b.move(m0, 0.8);
  p.tasks[4] = {{0, 1}, m0, m1, 0, 0};
  p.commands = {a.cmds, b.cmds};
  p.makespan_s = m1;
  p.lower_bound_s = m1 - 1.0;
  return p;
}

}  // namespace cafes::test
