#include "cafes/planner/design/limits.hpp"

#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"

namespace cafes::design_limits {

void check(double value, double max, const char* name, const char* unit, const std::string& where) {
  if (value <= max) return;
  throw InputError(where, fmt(value) + " " + unit + " exceed the limit design." + name + " = " + fmt(max) + " " + unit +
                              " (docs/limits.md)");
}

}  // namespace cafes::design_limits
