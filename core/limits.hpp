#pragma once
/// Work limits: every command bounds the work a request can ask for and checks the
/// bound before the work starts, so no input runs unbounded. A request beyond a limit
/// is an InputError (exit 2) that names the limit; the limits are listed, with their
/// reasons, in docs/limits.md (a new limit gets a row there).
///
///   inline constexpr WorkLimit max_tasks{"plan.tasks", 100000, "tasks"};
///   limits::max_tasks.check(tasks.size(), "scenario.json: $.tasks");
///   // scenario.json: $.tasks: 250000 tasks exceed the limit plan.tasks = 100000 tasks (docs/limits.md)
///
/// Limits shared by every command are below; a command's own limits live next to its
/// code (e.g. `scale_limits` in models/scale.hpp).
#include <string>

namespace cafes {

struct WorkLimit {
  const char* name;  ///< "<command or layer>.<what>", as in docs/limits.md
  double max;        ///< the largest value allowed
  const char* unit;  ///< what is counted: "tasks", "bytes", "sag solves"
  /// Throws InputError(where, ...) naming the limit when `value` > max (NaN counts as
  /// beyond). A double, so that products of counts cannot overflow on the way here.
  void check(double value, const std::string& where) const;
};

namespace limits {
/// Size of one input document (a file, a FIFO, a device or stdin).
inline constexpr WorkLimit input_bytes{"input.bytes", 256.0 * 1024 * 1024, "bytes"};
/// Nesting of arrays and objects in an input document.
inline constexpr WorkLimit json_depth{"input.json_depth", 100, "levels of nesting"};
}  // namespace limits

}  // namespace cafes
