#pragma once
/// Scores a run from the twin's log (true positions) and the executive's log (task events,
/// re-plans): how far from its place each task was done, how well crews kept their
/// separation, and how close neighbours came (docs/control.md, "Evaluating a run").
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cafes/planner/motion/scenario.hpp"

namespace cafes::control {

struct RunEvaluation {
  int tasks = 0;                  ///< tasks of the scenario
  int tasks_done = 0;             ///< tasks every member of which declared "end"
  int replans = 0;
  int task_events = 0;
  /// |true position − the task's place| at each task event (start: the pick / start place,
  /// end: the place / end place), over every member, m.
  double worst_task_error_m = 0;
  double mean_task_error_m = 0;
  double final_task_error_m = 0;  ///< at the last task event of the run
  /// Crews: |(x_b − x_a) − (place_b − place_a)| of neighbouring members at the events, m.
  double worst_pair_error_m = 0;
  /// Smallest clearance between neighbouring bodies in the twin's log, m (min_gap_m is the rule).
  double min_clearance_m = 0;
  std::string min_clearance_at;   ///< "A|B at t s"
};

/// Lines are the parsed JSON lines of the two logs.
RunEvaluation evaluate_run(const Scenario& scenario, const std::vector<nlohmann::json>& twin_log,
                           const std::vector<nlohmann::json>& executive_log);
/// Reads a JSON-lines file (InputError naming the line on a malformed one).
std::vector<nlohmann::json> read_json_lines(const std::string& path);

}  // namespace cafes::control
