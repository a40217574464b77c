#include "cafes/core/format.hpp"

#include <cstdio>

namespace cafes {

std::string fmt(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

std::string fmt(double value) { return fmt("%.6g", value); }

}  // namespace cafes
