#pragma once
/// An independent check of a schedule against its scenario: every rule of
/// docs/planning.md, written apart from the planner's own constraint handling.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace cafes {

struct Scenario;
struct Schedule;

struct Violation {
  std::string rule;     ///< short rule name, e.g. "non-crossing", "switch-time", "due"
  std::string cafe;     ///< CAFE id, or "" if not about one CAFE
  std::string task;     ///< task id, or ""
  double t_s = 0;       ///< when it happens
  std::string message;  ///< a full sentence with the offending values
};

std::vector<Violation> verify_schedule(const Scenario& scenario, const Schedule& schedule);

/// The verdict as a `cafes.verification/1` document.
nlohmann::json verification_to_json(const Scenario& scenario, const std::vector<Violation>& violations);

}  // namespace cafes
