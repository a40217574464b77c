#pragma once
/// The design as a `cafes.design/2` document and as an SVG (plan view + worst-case
/// sag profile). JSON only here, at the edge.
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "cafes/planner/design/design.hpp"

namespace cafes {

nlohmann::json design_to_json(const Greenhouse& house, const DesignResult& design);
std::string design_svg(const Greenhouse& house, const DesignResult& design);

}  // namespace cafes
