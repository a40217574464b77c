#include "cafes/planner/design/line_scenario.hpp"

#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/models/rig.hpp"

namespace cafes {

std::vector<double> line_start_positions_m(const Greenhouse& g, int cafes) {
  CAFES_REQUIRE(cafes >= 1, "cafes = " << cafes);
  const double lo = g.cafe.length_m / 2, hi = g.length_m - g.cafe.length_m / 2;
  const double pitch = g.cafe.length_m + g.limits.min_gap_m;
  std::vector<double> x(cafes);
  const bool zones = (hi - lo) / cafes >= pitch;
  for (int i = 0; i < cafes; ++i) {
    x[i] = zones || cafes == 1 ? lo + (i + 0.5) * (hi - lo) / cafes : lo + i * (hi - lo) / (cafes - 1);
  }
  return x;
}

nlohmann::json line_scenario_json(const Greenhouse& g, const LineSetup& line, const std::vector<LineTask>& tasks,
                                  double time_limit_s, std::uint64_t seed) {
  Rig rig = line_rig(g, line.pretension_N, line.supports_m);
  rig.name = line.name;
  nlohmann::json cafes = nlohmann::json::array();
  const std::vector<double> start = line_start_positions_m(g, line.cafes);
  for (int i = 0; i < line.cafes; ++i) {
    cafes.push_back({{"id", "c" + std::to_string(i + 1)},
                     {"position_m", start[i]},
                     {"mass_kg", g.cafe.mass_kg},
                     {"length_m", g.cafe.length_m}});
  }
  nlohmann::json jt = nlohmann::json::array();
  for (const LineTask& t : tasks) {
    nlohmann::json j = {{"id", t.id}, {"position_m", t.x_m}, {"duration_s", t.duration_s}};
    if (t.crew > 1) {
      j["cafes"] = t.crew;
      j["separation_m"] = t.separation_m;
    }
    if (t.payload_kg > 0) j["payload_kg"] = t.payload_kg;
    if (t.release_s > 0) j["release_s"] = t.release_s;
    if (t.due_s) j["due_s"] = *t.due_s;
    jt.push_back(std::move(j));
  }
  return {{"format", "cafes.scenario/1"},
          {"name", line.name},
          {"rig", rig_to_json(rig)},
          {"cafes", cafes},
          {"tasks", jt},
          {"options", {{"time_limit_s", time_limit_s}, {"seed", seed}}}};
}

LinePlan plan_line(const nlohmann::json& doc, const PlanOptions& options) {
  LinePlan lp;
  try {
    lp.scenario = scenario_from_json(JsonView(doc, doc.value("name", std::string("line"))));
  } catch (const InputError& e) {
    lp.plan.status = PlanStatus::infeasible;
    lp.plan.reason = e.reason();
    return lp;
  } catch (const Infeasible& e) {
    lp.plan.status = PlanStatus::infeasible;
    lp.plan.reason = e.what();
    return lp;
  }
  lp.plan = plan(lp.scenario, options);
  if (lp.plan.status == PlanStatus::optimal || lp.plan.status == PlanStatus::feasible) {
    lp.schedule = build_schedule(lp.scenario, lp.plan);
    lp.violations = verify_schedule(lp.scenario, *lp.schedule);
  }
  return lp;
}

}  // namespace cafes
