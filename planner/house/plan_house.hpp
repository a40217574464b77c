#pragma once
/// `cafes plan-house`: every line of a designed greenhouse planned for a day's tasks.
///
/// The tasks are assigned to the lines (assign.hpp); each line becomes one
/// `cafes.scenario/1` built from the design (line_scenario.hpp: the line's span, supports,
/// pretension and cables, its CAFEs at the middles of equal zones, its tasks at their crew
/// centres); the lines are planned in parallel on a pool of `jobs` threads and each
/// schedule is checked by the independent verifier. The lines are independent, so the
/// result does not depend on `jobs`.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cafes/planner/design/line_scenario.hpp"
#include "cafes/planner/house/assign.hpp"
#include "cafes/planner/house/house_tasks.hpp"

namespace cafes {

struct HousePlanOptions {
  int jobs = 0;                         ///< planning threads; ≤ 0: one per hardware thread
  std::optional<double> time_limit_s;   ///< per line; default: the task list's options.time_limit_s
  std::optional<double> effort;         ///< per line; default: the task list's options.effort
  std::function<bool()> terminate;      ///< polled by every line's search: true = stop it now (empty: never)
};

/// One line of the house, planned.
struct HouseLine {
  std::size_t index = 0;
  double y_m = 0;
  int cafes = 0;
  std::vector<int> tasks;   ///< HouseTasks::tasks indices, in the scenario's task order
  double work_s = 0;        ///< Σ duration × crew of its tasks, s
  nlohmann::json scenario;  ///< the `cafes.scenario/1` document it was planned from
  LinePlan result;          ///< plan, schedule and the verifier's findings
  double elapsed_s = 0;     ///< wall-clock time of planning it (not part of the document)

  /// "optimal" or "feasible" (a verified schedule), "infeasible", "timeout", or
  /// "rejected" (the schedule failed the verifier and is withheld).
  std::string status() const;
  /// Busy share of the line: work / (CAFEs × makespan); 0 without a schedule or work.
  double utilisation() const;
};

struct HousePlan {
  std::vector<HouseLine> lines;
  Assignment assignment;
  double makespan_s = 0;   ///< the latest line's makespan, s
  double time_limit_s = 0; ///< the planner's safety stop per line used, s
  double effort = 0;       ///< the planner's work limit per line used (0: none)
  /// Every task planned: none unassigned and every line verified.
  bool complete() const;
};

HousePlan plan_house(const HouseTasks& house, const HousePlanOptions& options);

}  // namespace cafes
