#include "cafes/planner/design/limits.hpp"

#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"

namespace cafes {

void check_work_limit(double value, double max, const std::string& name, const char* unit, const std::string& where) {
  if (value <= max) return;
  throw InputError(where, fmt(value) + " " + unit + " exceed the limit " + name + " = " + fmt(max) + " " + unit +
                              " (docs/limits.md)");
}

void design_limits::check(double value, double max, const char* name, const char* unit, const std::string& where) {
  check_work_limit(value, max, std::string("design.") + name, unit, where);
}

}  // namespace cafes
