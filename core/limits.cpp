#include "cafes/core/limits.hpp"

#include <cmath>

#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"

namespace cafes {

namespace {
/// Whole counts in full ("268435456"), anything else short ("1.5e+20").
std::string count_text(double x) { return std::abs(x) < 1e15 && std::floor(x) == x ? fmt("%.0f", x) : fmt(x); }
}  // namespace

void WorkLimit::check(double value, const std::string& where) const {
  if (value <= max) return;
  throw InputError(where, count_text(value) + " " + unit + " exceed the limit " + name + " = " + count_text(max) + " " +
                              unit + " (docs/limits.md)");
}

}  // namespace cafes
