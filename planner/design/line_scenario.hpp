#pragma once
/// One line of a designed house as a planning problem (`cafes.scenario/1`): the line's
/// rig (line_rig: the greenhouse's drive, clamp and cables at the design's pretension
/// and supports), its CAFEs at their start positions, the tasks along it. The design's
/// throughput check plans a representative day this way (throughput.hpp), and the house
/// planner every line of a day's task list (planner/house/).
///
/// Frame: x along the line from the left anchor, m; times in s from the start of the day.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cafes/planner/design/greenhouse.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"

namespace cafes {

/// A task on one line (a `visit` of the scenario).
struct LineTask {
  std::string id;
  double x_m = 0;             ///< the crew's centre along the line during the task, m
  double duration_s = 0;      ///< dwell, s
  int crew = 1;               ///< neighbouring CAFEs working together
  double separation_m = 0;    ///< centre distance of neighbouring members (crew > 1), m
  double payload_kg = 0;      ///< held by the crew during the task, shared equally, kg
  double release_s = 0;       ///< earliest start, s
  std::optional<double> due_s;  ///< latest end, s
};

/// The line as the design sized it.
struct LineSetup {
  std::string name;                 ///< scenario and rig name
  double pretension_N = 0;          ///< per cable
  std::vector<double> supports_m;
  int cafes = 0;
};

/// Start positions of `cafes` CAFEs on a line of the house: the middles of equal zones,
/// lo + (i + ½)·(hi − lo)/n, or — when those are closer than body + min_gap — spread from
/// end to end, lo + i·(hi − lo)/(n − 1). [lo, hi] is the centres' travel range. m, increasing.
std::vector<double> line_start_positions_m(const Greenhouse& house, int cafes);

/// The scenario document of one line: `name`, the rig inline, CAFEs "c1" … "cN" (mass and
/// body from the greenhouse) at line_start_positions_m, the tasks as visits, and the
/// planner's options (time limit, seed).
nlohmann::json line_scenario_json(const Greenhouse& house, const LineSetup& line, const std::vector<LineTask>& tasks,
                                  double time_limit_s, std::uint64_t seed);

/// A line planned and checked by the independent verifier.
struct LinePlan {
  Scenario scenario;                  ///< as loaded from the document (empty when refused)
  PlanResult plan;                    ///< the planner's result (status infeasible when refused)
  std::optional<Schedule> schedule;   ///< built when the planner found one
  std::vector<Violation> violations;  ///< the verifier's findings on it (empty: verified)
  bool verified() const { return schedule && violations.empty(); }
};

/// Loads the scenario document (the loader's checks apply: a task the line cannot do
/// in time — a due time below the nearest CAFE's reach, a task hemmed in — makes the
/// line infeasible with the loader's message), plans it with `options`, builds the
/// schedule and verifies it.
LinePlan plan_line(const nlohmann::json& scenario, const PlanOptions& options);

}  // namespace cafes
