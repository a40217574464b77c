#pragma once
/// Work limits of `cafes plan-house` (listed with their reasons in docs/limits.md),
/// checked before the work starts; beyond one is an InputError (exit 2) naming it.
#include <string>

#include "cafes/planner/design/limits.hpp"

namespace cafes::house_limits {

inline constexpr double max_tasks = 100000;          ///< tasks in one house task list
inline constexpr double max_tasks_per_line = 20000;  ///< tasks one line is given to plan
inline constexpr double max_jobs = 256;              ///< planning threads (--jobs)
inline constexpr double max_time_limit_s = 3600;     ///< the planner's safety stop per line, s
inline constexpr double max_effort = 3600;           ///< the planner's work limit per line (≈ s of evaluations)

/// Throws InputError(where, ...) when `value` > `max` (NaN counts as beyond):
/// "<where>: 200000 tasks exceed the limit plan-house.tasks = 100000 tasks (docs/limits.md)".
inline void check(double value, double max, const char* name, const char* unit, const std::string& where) {
  check_work_limit(value, max, std::string("plan-house.") + name, unit, where);
}

}  // namespace cafes::house_limits
