#pragma once
/// The motion planner: assigns, sequences and times every task of a Scenario and
/// returns each CAFE's clamp commands.
///
/// Times below are command/effect times in s from the start of the plan; all
/// positions are CAFE centres along the cable, m.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cafes/models/kinematics.hpp"
#include "cafes/planner/motion/scenario.hpp"

namespace cafes {

enum class PlanStatus {
  optimal,      ///< the lower bound proves the makespan
  feasible,     ///< a verified schedule, optimality not proven
  infeasible,   ///< proven: no schedule exists (reason says which task / constraint)
  timeout,      ///< no schedule found within the time limit
};
const char* to_string(PlanStatus status);

/// When one task is done and by whom.
struct TaskTiming {
  std::vector<int> cafes;    ///< members, left to right (Scenario::cafes indices)
  double start_s = 0;        ///< visit: dwell start; carry: pick start; mirror: move start
  double end_s = 0;          ///< visit: dwell end; carry: place end; mirror: move end
  double pick_end_s = 0;     ///< carry only: end of the pick dwell (the move starts)
  double place_start_s = 0;  ///< carry only: arrival at the place
};

struct PlanProgress {
  double elapsed_s;
  double best_makespan_s;    ///< +inf while none
  double lower_bound_s;
};

struct PlanOptions {
  double time_limit_s = 2.0;
  std::uint64_t seed = 1;
  double stagger_s = 0.0;    ///< min time between clamp-on events of different CAFEs (groups excepted)
  std::function<void(const PlanProgress&)> on_progress;  ///< called when the best or the bound improves
};

struct PlanResult {
  PlanStatus status = PlanStatus::timeout;
  std::string reason;                              ///< for infeasible / timeout
  double makespan_s = 0;
  double lower_bound_s = 0;
  std::vector<std::vector<ClampCommand>> commands; ///< per CAFE (Scenario::cafes order)
  std::vector<TaskTiming> tasks;                   ///< per task (Scenario::tasks order)
  // search statistics
  long long evaluations = 0;
  double elapsed_s = 0;
};

/// Plans `scenario`. Never throws for infeasible problems: returns a typed status.
/// Deterministic for a given seed (wall-clock time limits aside, see docs).
PlanResult plan(const Scenario& scenario, const PlanOptions& options);

}  // namespace cafes
