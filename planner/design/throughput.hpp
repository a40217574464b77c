#pragma once
/// The design's throughput by the real planner. The closed form (tasks × (duration + two
/// clamp switches) + two sweeps of the line ≤ CAFEs × shift) only proposes a CAFE count;
/// the count a design reports is one the motion planner meets: a representative day of
/// the line's work is planned on the designed line and must end within the shift.
///
/// The representative day of line i: round(work.tasks_per_m2_per_day × the covered bed
/// area the line serves) tasks, each work.task_duration_s long carrying cafe.payload_kg,
/// at points drawn uniformly over that area (a constrained Delaunay triangulation of it,
/// a triangle chosen by area, a uniform point in it) from SplitMix64 seeded with
/// day_seed(seed, i); the task's position along the line is the point's x, inside the
/// CAFEs' travel range.
#include <cstdint>
#include <string>
#include <vector>

#include "cafes/planner/design/coverage.hpp"
#include "cafes/planner/design/line_scenario.hpp"

namespace cafes {

/// What planning a line's representative day gave.
struct DayPlan {
  int tasks = 0;
  std::uint64_t seed = 0;      ///< of the day's generator (the planner gets the greenhouse's seed)
  std::string status;          ///< the planner's: "optimal", "feasible", "infeasible", "timeout"
  std::string reason;          ///< when no schedule was found
  double makespan_s = 0;       ///< verified schedule's makespan (+inf when none)
  double lower_bound_s = 0;
  long long evaluations = 0;
};

/// The seed of line `line`'s representative day for the greenhouse's `seed`.
std::uint64_t day_seed(std::uint64_t seed, std::size_t line);

/// The representative day of a line serving `served` (regions of covered bed area).
std::vector<LineTask> representative_day(const Greenhouse& house, const std::vector<PlanRegion>& served,
                                         double tasks_per_day, std::uint64_t seed);

/// The planner's options for a representative day: a deterministic work limit (effort 1,
/// about a second of evaluations), so the design is the same on any machine, a 30 s
/// safety stop (it cuts the work short only on a very slow machine) and `seed`.
PlanOptions day_plan_options(std::uint64_t seed);

/// Plans `day` on the line and verifies the schedule; throws std::logic_error when the
/// planner's schedule fails the verifier (a bug, never an answer).
DayPlan plan_day(const Greenhouse& house, const LineSetup& line, const std::vector<LineTask>& day,
                 std::uint64_t day_seed, const PlanOptions& options);

}  // namespace cafes
