#include "cafes/core/plausible.hpp"

#include <atomic>
#include <cmath>
#include <iostream>
#include <mutex>
#include <utility>
#include <vector>

#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"

namespace cafes {

namespace {

std::atomic<bool> g_strict{false};
std::mutex g_handler_mutex;
WarningHandler g_handler;

struct UnitSlip {
  const char* unit;    ///< the quantity's unit
  const char* slip;    ///< the unit the number was probably meant in
  double factor;       ///< value in `unit` = number · factor
};

// The likely slips, most likely first.
const std::vector<UnitSlip>& unit_slips() {
  static const std::vector<UnitSlip> slips = {
      {"m", "mm", 1e-3},       {"m", "cm", 1e-2},      {"m", "km", 1e3},
      {"m/s", "mm/s", 1e-3},   {"m/s", "cm/s", 1e-2},  {"m/s", "km/h", 1 / 3.6},
      {"N", "kN", 1e3},        {"N", "kgf", 9.80665},
      {"kg", "g", 1e-3},       {"kg", "t", 1e3},
      {"s", "ms", 1e-3},       {"s", "min", 60},       {"s", "h", 3600},
      {"Pa", "kPa", 1e3},      {"Pa", "MPa", 1e6},     {"Pa", "GPa", 1e9},
      {"N/m", "kN/m", 1e3},    {"kg/m", "g/m", 1e-3},
  };
  return slips;
}

std::string with_unit(double value, const std::string& unit) { return fmt(value) + (unit.empty() ? "" : " " + unit); }

}  // namespace

void set_strict(bool strict) { g_strict = strict; }
bool strict() { return g_strict; }

void set_warning_handler(WarningHandler handler) {
  std::lock_guard lock(g_handler_mutex);
  g_handler = std::move(handler);
}

void warn(const std::string& where, const std::string& message) {
  std::lock_guard lock(g_handler_mutex);
  if (g_handler) {
    g_handler(where, message);
  } else {
    std::cerr << "warning: " << where << ": " << message << "\n";
  }
}

void check_plausible(double value, const PlausibleRange& range, const std::string& where, const std::string& hint) {
  if (!std::isfinite(value) || (value >= range.lo && value <= range.hi)) return;
  std::string message = with_unit(value, range.unit) + " is implausible (expected " + fmt(range.lo) + " to " +
                        with_unit(range.hi, range.unit) + ")";
  std::string why = hint;
  if (why.empty()) {
    for (const UnitSlip& s : unit_slips()) {
      const double meant = value * s.factor;
      if (s.unit == range.unit && meant >= range.lo && meant <= range.hi) {
        why = "did you mean " + fmt(value) + " " + s.slip + " = " + fmt(meant) + "?";
        break;
      }
    }
  }
  if (!why.empty()) message += ": " + why;
  if (g_strict) throw InputError(where, message + " (an error under --strict)");
  warn(where, message);
}

}  // namespace cafes
