#pragma once
/// Error types shared by every command.
///
/// - InputError: the input is malformed (bad JSON, a missing field, a value out of
///   range, a bad option). The CLI prints "<where>: <reason>" and exits with code 2.
/// - Infeasible: the input is well formed but the problem it states has no answer
///   (a task no CAFE can reach, a design that cannot meet a limit). Exit code 1.
/// - CAFES_REQUIRE: a precondition of a library function; the message prints the
///   offending values. Violations are programming errors (std::invalid_argument).
#include <sstream>
#include <stdexcept>
#include <string>

namespace cafes {

class InputError : public std::runtime_error {
 public:
  /// @param where JSON path ("rig.json: $.cables.pretension_N") or option ("--at").
  /// @param reason what is wrong, with the offending value.
  InputError(std::string where, std::string reason)
      : std::runtime_error(where + ": " + reason), where_(std::move(where)), reason_(std::move(reason)) {}
  const std::string& where() const { return where_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string where_;
  std::string reason_;
};

class Infeasible : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cafes

/// Throws std::invalid_argument unless `cond` holds. `msg` is a stream expression,
/// e.g. CAFES_REQUIRE(span_m > 0, "span_m = " << span_m).
#define CAFES_REQUIRE(cond, msg)                                                       \
  do {                                                                                 \
    if (!(cond)) {                                                                     \
      std::ostringstream cafes_require_os_;                                            \
      cafes_require_os_ << "precondition failed: " #cond " (" << msg << ") at "        \
                        << __FILE__ << ":" << __LINE__;                                \
      throw std::invalid_argument(cafes_require_os_.str());                            \
    }                                                                                  \
  } while (false)
