#pragma once
/// Plausibility warnings: a value that is valid but far outside its physical range
/// (`--max-sag 13`, a pretension of 0.5 N, a strand speed of 105 m/s) is most likely a
/// unit slip. It is reported, with where it came from and the likely mistake, without
/// stopping the run; in strict mode (`cafes --strict`) it is an InputError (exit 2).
///
///   check_plausible(13, {1e-4, 1, "m"}, "--max-sag");
///   // warning: --max-sag: 13 m is implausible (expected 0.0001 to 1 m): did you mean 13 mm = 0.013?
///
/// Loaders use JsonView::plausible(), which names the JSON path.
#include <functional>
#include <string>

namespace cafes {

/// The range a quantity normally lies in, and its unit ("m", "m/s", "N", "kg", "s", "Pa",
/// "N/m", "kg/m", ...; the unit names the value in messages and picks the unit slips
/// that are suggested).
struct PlausibleRange {
  double lo;
  double hi;
  std::string unit;
};

/// Reports `value` when it lies outside `range`. `hint` says what the mistake probably
/// is; without one, a value that would be plausible in a unit a thousand (or a hundred)
/// times smaller or larger gets that suggestion ("did you mean 13 mm = 0.013?").
/// Throws InputError(where, ...) in strict mode; otherwise hands the warning to the
/// warning handler.
void check_plausible(double value, const PlausibleRange& range, const std::string& where,
                     const std::string& hint = {});

/// Strict mode: implausible values are errors. Off by default; `cafes --strict` turns it on.
void set_strict(bool strict);
bool strict();

/// Where warnings go. The default prints "warning: <where>: <message>" to stderr; an
/// empty function restores it.
using WarningHandler = std::function<void(const std::string& where, const std::string& message)>;
void set_warning_handler(WarningHandler handler);

/// Reports a warning through the warning handler (for warnings that are not about a
/// range, e.g. a position outside the travel range).
void warn(const std::string& where, const std::string& message);

}  // namespace cafes
