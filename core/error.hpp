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
#include <vector>

namespace cafes {

class InputError : public std::runtime_error {
 public:
  /// One problem found in the input.
  struct Problem {
    std::string where;   ///< JSON path ("rig.json: $.cables.pretension_N") or option ("--at")
    std::string reason;  ///< what is wrong, with the offending value
  };
  /// @param where JSON path ("rig.json: $.cables.pretension_N") or option ("--at").
  /// @param reason what is wrong, with the offending value.
  InputError(std::string where, std::string reason) : InputError(std::vector<Problem>{{std::move(where), std::move(reason)}}) {}
  /// Several problems at once (e.g. every unknown key of a document); what() has one
  /// "<where>: <reason>" line per problem. `problems` must not be empty.
  explicit InputError(std::vector<Problem> problems)
      : std::runtime_error(join(problems)), problems_(std::move(problems)) {}
  /// The first problem.
  const std::string& where() const { return problems_.front().where; }
  const std::string& reason() const { return problems_.front().reason; }
  const std::vector<Problem>& problems() const { return problems_; }

 private:
  static std::string join(const std::vector<Problem>& problems) {
    std::string text;
    for (const Problem& p : problems) text += (text.empty() ? "" : "\n") + p.where + ": " + p.reason;
    return text;
  }
  std::vector<Problem> problems_;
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
