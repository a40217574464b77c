#pragma once
/// Work limits of `cafes design` (listed with their reasons in docs/limits.md): the
/// size of the work a greenhouse may ask for, checked before the work starts. A request
/// beyond one is an InputError (exit 2) that names the limit.
#include <string>

namespace cafes::design_limits {

inline constexpr double max_length_m = 10000;       ///< house length (along the lines), m
inline constexpr double max_width_m = 10000;        ///< house width (across the lines), m
inline constexpr double max_posts = 1000;           ///< posts where supports may stand
inline constexpr double max_vertices = 10000;       ///< polygon vertices, beds and obstacles together
inline constexpr double max_tasks_per_m2_per_day = 1e6;  ///< work density (a task per mm² per day)
inline constexpr double max_lines = 200;            ///< lines in one house
inline constexpr double max_cafes_per_line = 1000;  ///< CAFEs one line may need
inline constexpr double max_day_tasks = 20000;      ///< tasks of one line's representative day

/// Throws InputError(where, ...) when `value` > `max` (NaN counts as beyond):
/// "<where>: 1200 posts exceed the limit design.posts = 1000 posts (docs/limits.md)".
/// `name` is the limit's name without the command ("posts").
void check(double value, double max, const char* name, const char* unit, const std::string& where);

}  // namespace cafes::design_limits

namespace cafes {
/// The check behind every command's limits: `name` is the full name ("plan-house.tasks").
void check_work_limit(double value, double max, const std::string& name, const char* unit, const std::string& where);
}  // namespace cafes
