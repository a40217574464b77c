#pragma once
/// Parsing of numeric list options ("0.5,1,2.25" or "start:stop:step") for the CLI.
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "cafes/core/error.hpp"

namespace cafes::cli {

/// One finite number; InputError naming `option` otherwise.
inline double parse_number(const std::string& text, const std::string& option) {
  const char* begin = text.c_str();
  while (*begin == ' ') ++begin;
  char* end = nullptr;
  const double x = std::strtod(begin, &end);
  while (end && *end == ' ') ++end;
  if (*begin == '\0' || end == begin || *end != '\0') {
    throw InputError(option, "\"" + text + "\" is not a number");
  }
  if (!std::isfinite(x)) throw InputError(option, "\"" + text + "\" is not a finite number");
  return x;
}

/// "a,b,c" → numbers; with `allow_range`, also "start:stop:step" (inclusive of stop).
inline std::vector<double> parse_number_list(const std::string& text, const std::string& option,
                                             bool allow_range = false) {
  std::vector<double> out;
  if (allow_range && text.find(':') != std::string::npos) {
    std::vector<double> parts;
    std::size_t pos = 0;
    while (true) {
      const std::size_t colon = text.find(':', pos);
      parts.push_back(parse_number(text.substr(pos, colon - pos), option));
      if (colon == std::string::npos) break;
      pos = colon + 1;
    }
    if (parts.size() != 3) throw InputError(option, "a range is start:stop:step, got \"" + text + "\"");
    const double a = parts[0], b = parts[1], step = parts[2];
    if (!(step > 0) || b < a) {
      throw InputError(option, "range \"" + text + "\" needs start <= stop and step > 0");
    }
    const double count = std::floor((b - a) / step + 1e-9) + 1;
    if (count > 10000) throw InputError(option, "range \"" + text + "\" has more than 10000 values");
    for (int i = 0; i < static_cast<int>(count); ++i) out.push_back(a + i * step);
    return out;
  }
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    const std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    out.push_back(parse_number(item, option + " (value " + std::to_string(out.size() + 1) + ")"));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

}  // namespace cafes::cli
