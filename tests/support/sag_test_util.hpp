#pragma once
// Rigs for the sag tests, built through the loader from the bundled lab rig.
#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/models/rig.hpp"
#include "tests/support/cli_util.hpp"

namespace cafes::test {

/// The lab rig's JSON (data/rigs/epfl-1.5m.json).
inline nlohmann::json lab_rig_json() {
  return nlohmann::json::parse(read_file(source_path("data/rigs/epfl-1.5m.json")));
}

/// The lab rig stretched to `span_m` (travel over the whole span), with `model`.
inline nlohmann::json rig_json(double span_m, const std::string& model = "paper") {
  nlohmann::json j = lab_rig_json();
  j["span_m"] = span_m;
  j["travel_m"] = {0.0, span_m};
  j["sag_model"] = model;
  return j;
}

inline Rig rig_of(const nlohmann::json& j) { return rig_from_json(JsonView(j, "test-rig")); }

}  // namespace cafes::test
