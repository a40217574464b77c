#include "cafes/core/format.hpp"

#include <cstdio>

namespace cafes {

std::string fmt(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

std::string fmt(double value) { return fmt("%.6g", value); }

std::string count_of(long long count, const std::string& singular, const std::string& plural) {
  return std::to_string(count) + " " + (count == 1 ? singular : plural.empty() ? singular + "s" : plural);
}

}  // namespace cafes
