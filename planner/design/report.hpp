#pragma once
/// The design as a `cafes.design/3` document and as an SVG (plan view + worst-case
/// sag profile). JSON only here, at the edge.
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "cafes/planner/design/design.hpp"

namespace cafes {

class JsonView;

nlohmann::json design_to_json(const Greenhouse& house, const DesignResult& design);
/// Reads what a design document says about its lines (a design planned from, e.g. by
/// `cafes plan-house`): the greenhouse's name, the status, the placement and per line
/// `y_m`, `supports_m`, `pretension_N`, `cafes`, `worst_sag_m`, `max_tension_N`,
/// `anchor_load_N`. Structure errors throw InputError naming the JSON path.
DesignResult design_from_json(const JsonView& view);
std::string design_svg(const Greenhouse& house, const DesignResult& design);

}  // namespace cafes
