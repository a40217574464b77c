// `cafes.sag/2`: the checked load case, the sag solve and its document.
#include "cafes/models/sag_report.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/core/version.hpp"

namespace cafes {

std::vector<CafeLoad> load_case_from_json(const JsonView& root) {
  root.expect_format("cafes.loads/1");
  const JsonView list = root.at("cafes");
  list.require(list.is_array() && list.size() > 0, "expected a non-empty array of CAFEs");
  kSagMaxCafes.check(static_cast<double>(list.size()), list.where());
  std::vector<CafeLoad> out;
  for (const JsonView& c : list.items()) {
    c.expect_object();
    const double x = c.number("position_m");
    const double m = c.number_or("mass_kg", 1.4);
    const double p = c.number_or("payload_kg", 0.0);
    c.plausible("mass_kg", kCafeMassRange);
    c.plausible("payload_kg", kPayloadRange);
    out.push_back({x, m, p, c.at("position_m").where(), c.where() + ".mass_kg", c.where() + ".payload_kg"});
  }
  root.expect_all_read();
  return out;
}

SagReport analyse_sag(const Rig& rig, std::vector<CafeLoad> cafes) {
  SagReport rep;
  rep.rig = rig;
  // Every CAFE must stand on the span; the clamp must be able to hold it.
  std::vector<PointLoad> loads;
  HoldingCheck worst_clamp{};
  worst_clamp.safety_factor = INFINITY;
  for (const CafeLoad& c : cafes) {
    if (!(c.position_m > 0 && c.position_m < rig.span_m)) {
      throw InputError(c.where, "position " + fmt("%g", c.position_m) + " m is outside the span (0, " +
                                    fmt("%g", rig.span_m) + ") m of rig \"" + rig.name + "\"");
    }
    if (c.position_m < rig.travel_min_m || c.position_m > rig.travel_max_m) {
      rep.warnings.push_back(c.where + ": position " + fmt(c.position_m) + " m is outside the travel range [" +
                             fmt(rig.travel_min_m) + ", " + fmt(rig.travel_max_m) + "] m");
    }
    const HoldingCheck h = check_cafe_load(rig, c.mass_kg, c.payload_kg, c.mass_where.empty() ? c.where : c.mass_where,
                                           c.payload_where.empty() ? c.where : c.payload_where);
    if (h.safety_factor < worst_clamp.safety_factor) worst_clamp = h;
    loads.push_back({c.position_m, c.mass_kg + c.payload_kg});
  }
  rep.result = solve_sag(rig, loads);
  const SagResult& r = rep.result;
  if (!r.converged) {
    throw Infeasible("the " + std::string(to_string(rig.sag_model)) + " sag solver did not converge after " +
                     std::to_string(r.iterations) + " Newton iterations (largest force imbalance " +
                     fmt("%.3g", r.max_residual_N) + " N)");
  }
  rep.cafes = std::move(cafes);
  rep.clamp = worst_clamp;
  return rep;
}

nlohmann::ordered_json sag_to_json(const SagReport& rep) {
  const Rig& rig = rep.rig;
  const SagResult& r = rep.result;
  const int n_cables = rig.cables.count;
  nlohmann::ordered_json j;
  j["format"] = "cafes.sag/2";
  j["generator"] = generator();
  j["rig"] = rig.name;
  j["sag_model"] = to_string(rig.sag_model);
  j["cables"] = n_cables;
  nlohmann::ordered_json pos = nlohmann::ordered_json::array(), mass = pos, pay = pos;
  for (const CafeLoad& c : rep.cafes) pos.push_back(c.position_m), mass.push_back(c.mass_kg), pay.push_back(c.payload_kg);
  j["positions_m"] = pos;
  j["masses_kg"] = mass;
  j["payloads_kg"] = pay;
  j["sag_m"] = r.sag_m;
  j["max_sag_m"] = r.max_sag_m;
  j["max_sag_position_m"] = r.max_sag_position_m;
  j["node_positions_m"] = r.node_position_m;
  j["node_sag_m"] = r.node_sag_m;
  j["segment_tensions_total_N"] = r.segment_tension_total_N;
  j["max_tension_total_N"] = r.max_tension_total_N;
  j["max_tension_per_cable_N"] = r.max_tension_total_N / n_cables;
  j["anchor_load_total_N"] = r.anchor_load_total_N;
  j["left_anchor_load_total_N"] = r.left_anchor_load_total_N;
  j["right_anchor_load_total_N"] = r.right_anchor_load_total_N;
  j["support_loads_total_N"] = r.support_load_total_N;
  if (rig.cables.breaking_load_N) {
    j["tension_safety_factor"] = *rig.cables.breaking_load_N * n_cables / r.max_tension_total_N;
    j["breaking_load_exceeded"] = r.max_tension_total_N / n_cables > *rig.cables.breaking_load_N;
  }
  const HoldingCheck& c = rep.clamp;
  j["clamp"] = {{"normal_force_N", c.normal_force_N},
                {"holding_force_N", c.holding_force_N},
                {"required_force_N", c.required_force_N},
                {"margin_N", c.margin_N},
                {"safety_factor", c.safety_factor}};
  j["iterations"] = r.iterations;
  j["converged"] = r.converged;
  return j;
}

}  // namespace cafes
