#pragma once
/// CLI11 validators for numeric options with readable messages ("must be a finite
/// number > 0, got -1") instead of CLI11's ranges, which print DBL_MAX in full.
#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

#include "cafes/core/format.hpp"

namespace cafes::cli {

namespace detail {
/// A validator for a finite number for which `ok` holds; `what` completes "must be a finite number ...".
template <class Ok>
CLI::Validator number_validator(Ok ok, const std::string& what) {
  return CLI::Validator(
      [ok, what](std::string& text) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        if (text.empty() || end == text.c_str() || *end != '\0') return "\"" + text + "\" is not a number";
        if (!std::isfinite(x) || !ok(x)) return "must be a finite number " + what + ", got " + text;
        return {};
      },
      what);
}
}  // namespace detail

inline CLI::Validator positive_number() {
  return detail::number_validator([](double x) { return x > 0; }, "> 0");
}
inline CLI::Validator non_negative_number() {
  return detail::number_validator([](double x) { return x >= 0; }, ">= 0");
}
/// lo <= x <= hi.
inline CLI::Validator number_in(double lo, double hi) {
  return detail::number_validator([lo, hi](double x) { return x >= lo && x <= hi; },
                                  "in [" + fmt(lo) + ", " + fmt(hi) + "]");
}

}  // namespace cafes::cli
