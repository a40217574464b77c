#include "cafes/planner/design/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/core/svg.hpp"

namespace cafes {

namespace {

nlohmann::json constraint_json(const DesignConstraint& c) {
  nlohmann::json j = {{"name", c.name},   {"unit", c.unit},       {"value", c.value},
                      {"limit", c.limit}, {"slack", c.slack},     {"binding", c.binding},
                      {"multiplier", c.multiplier ? nlohmann::json(*c.multiplier) : nlohmann::json(nullptr)}};
  j["multiplier_unit"] = c.multiplier ? "cost/" + c.unit : "";
  if (c.unit == "m" && c.multiplier) j["saving_per_mm"] = *c.multiplier / 1000.0;
  return j;
}

/// A whole number as a JSON integer while it fits one.
nlohmann::json whole(double x) { return std::abs(x) < 9e15 ? nlohmann::json(static_cast<long long>(x)) : nlohmann::json(x); }

/// The representative day the planner planned on the line (null when the line has no design).
nlohmann::json day_json(const LineDesign& l) {
  if (l.cafes == 0) return nullptr;
  const DayPlan& d = l.day;
  nlohmann::json j = {{"tasks", d.tasks},
                      {"status", d.status},
                      {"makespan_s", d.makespan_s},
                      {"lower_bound_s", d.lower_bound_s},
                      {"cafes_added", l.cafes_added},
                      {"evaluations", d.evaluations}};
  return j;
}

nlohmann::json row_json(const TradeOffRow& r) {
  return {{"cafes", r.cafes},
          {"supports", r.supports},
          {"max_span_m", r.max_span_m},
          {"pretension_N", r.feasible ? nlohmann::json(r.pretension_N) : nlohmann::json(nullptr)},
          {"worst_sag_m", r.feasible ? nlohmann::json(r.worst_sag_m) : nlohmann::json(nullptr)},
          {"cost", r.feasible ? nlohmann::json(r.cost) : nlohmann::json(nullptr)},
          {"feasible", r.feasible},
          {"status", r.status}};
}

}  // namespace

nlohmann::json design_to_json(const Greenhouse& g, const DesignResult& d) {
  nlohmann::json lines = nlohmann::json::array();
  nlohmann::json table = nlohmann::json::array();
  for (std::size_t i = 0; i < d.lines.size(); ++i) {
    const LineDesign& l = d.lines[i];
    nlohmann::json rows = nlohmann::json::array();
    for (const TradeOffRow& r : l.trade_off) {
      rows.push_back(row_json(r));
      nlohmann::json t = row_json(r);
      t["line"] = i;
      table.push_back(t);
    }
    nlohmann::json cons = nlohmann::json::array();
    for (const auto& c : l.constraints) cons.push_back(constraint_json(c));
    lines.push_back({{"y_m", l.y_m},
                     {"supports_m", l.supports_m},
                     {"pretension_N", l.pretension_N},
                     {"cafes", l.cafes},
                     {"worst_sag_m", l.worst_sag_m},
                     {"max_tension_N", l.max_tension_N},
                     {"anchor_load_N", l.anchor_load_N},
                     {"worst_placement_m", l.worst_placement_m},
                     {"analytic_worst",
                      {{"placement_m", l.analytic_placement_m},
                       {"elastic_sag_m", l.analytic_elastic_sag_m},
                       {"taut_string_sag_m", l.taut_worst_sag_m}}},
                     {"calibration", {{"kappa_sag", l.kappa_sag}, {"kappa_tension", l.kappa_tension}}},
                     {"clamp", {{"required_N", l.clamp_required_N}, {"holding_N", l.clamp_holding_N}}},
                     {"work",
                      {{"area_m2", l.area_m2},
                       {"tasks_per_day", l.tasks_per_day},
                       {"time_per_cafe_s", l.work_time_per_cafe_s},
                       {"min_cafes", whole(l.min_cafes)},
                       {"planned_day", day_json(l)}}},
                     {"cost", l.cost},
                     {"cost_breakdown",
                      {{"cafes", l.cost_cafes},
                       {"supports", l.cost_supports},
                       {"anchors", l.cost_anchors},
                       {"line_fixed", l.cost_fixed},
                       {"cable", l.cost_cable}}},
                     {"constraints", cons},
                     {"trade_off", rows},
                     {"ipopt", {{"status", l.ipopt_status}, {"iterations", l.ipopt_iterations}}},
                     {"nlopt", {{"result", l.nlopt_result}, {"evaluations", l.nlopt_evaluations}}}});
  }
  nlohmann::json cons = nlohmann::json::array();
  for (const auto& c : d.constraints) cons.push_back(constraint_json(c));
  nlohmann::json j = {
      {"format", "cafes.design/2"},
      {"greenhouse", g.name},
      {"status", d.feasible ? "optimal" : "infeasible"},
      {"placement", to_string(d.placement)},
      {"seed", g.seed},
      {"lines", lines},
      {"coverage", d.coverage},
      {"bed_area_m2", d.bed_area_m2},
      {"covered_area_m2", d.covered_area_m2},
      {"cost", d.cost},
      {"constraints", cons},
      {"trade_off", table},
      {"multiplier_convention",
       "multiplier = Ipopt's constraint multiplier = cost saved per unit the limit is relaxed (cost units per m "
       "for sag: saving_per_mm = multiplier / 1000; per N for forces); >= 0; null for integer constraints"},
      {"solver",
       {{"ipopt", {{"status", d.ipopt_status}, {"solves", d.ipopt_solves}, {"failures", d.ipopt_failures}}},
        {"nlopt", {{"algorithm", "LN_COBYLA"}, {"evaluations", d.nlopt_evaluations}}}}}};
  if (!d.feasible) {
    j["infeasible"] = {{"constraint", d.failed_constraint}, {"line", d.failed_line}, {"reason", d.reason}};
  }
  return j;
}

DesignResult design_from_json(const JsonView& v) {
  v.expect_format("cafes.design/2");
  DesignResult d;
  d.name = v.string_or("greenhouse", "");
  const std::string status = v.at("status").string();
  v.at("status").require(status == "optimal" || status == "infeasible",
                         "expected \"optimal\" or \"infeasible\", got \"" + status + "\"");
  d.feasible = status == "optimal";
  if (const auto p = v.find("placement")) {
    const std::string s = p->string();
    p->require(s == "worst" || s == "even", "expected \"worst\" or \"even\", got \"" + s + "\"");
    d.placement = s == "even" ? Placement::even : Placement::worst;
  }
  for (const JsonView& l : v.at("lines").items()) {
    l.expect_object();
    LineDesign line;
    line.y_m = l.number("y_m");
    line.supports_m = l.at("supports_m").numbers();
    line.cafes = static_cast<int>(l.at("cafes").integer(0, 1000000));
    line.pretension_N = line.cafes > 0 ? l.positive("pretension_N") : l.non_negative("pretension_N");
    line.worst_sag_m = l.non_negative("worst_sag_m");
    line.max_tension_N = l.non_negative("max_tension_N");
    line.anchor_load_N = l.non_negative_or("anchor_load_N", 0.0);
    d.lines.push_back(std::move(line));
  }
  d.cost = v.number_or("cost", 0.0);
  return d;
}

std::string design_svg(const Greenhouse& g, const DesignResult& d) {
  const double W = 1000, margin = 40, plan_w = W - 2 * margin;
  double sx = plan_w / g.length_m;
  double sy = sx;
  bool exaggerated = false;
  if (g.width_m * sy < 120) {
    sy = 120 / g.width_m;
    exaggerated = true;
  }
  if (g.width_m * sy > 420) sy = sx = std::min(sx, 420 / g.width_m);
  const double plan_h = g.width_m * sy;
  const double chart_top = margin + plan_h + 50;
  const double chart_h = 320;
  svg::Document doc(W, chart_top + chart_h + 20);
  auto X = [&](double x) { return margin + x * sx; };
  auto Y = [&](double y) { return margin + (g.width_m - y) * sy; };  // y up in the plan
  auto pts = [&](const std::vector<PlanPoint>& p) {
    std::vector<std::pair<double, double>> out;
    for (const auto& [x, y] : p) out.emplace_back(X(x), Y(y));
    return out;
  };
  char title[256];
  std::snprintf(title, sizeof title, "%s: %zu lines, coverage %.1f %%, cost %.0f (%s)%s", g.name.c_str(),
                d.lines.size(), 100 * d.coverage, d.cost, d.feasible ? "optimal" : "infeasible",
                exaggerated ? "; y scale exaggerated" : "");
  doc.text(margin, 24, title, 14);
  doc.rect(X(0), Y(g.width_m), g.length_m * sx, plan_h, "#fafafa", "#444");
  for (const PlanRegion& r : d.bed_regions) {
    for (std::size_t k = 0; k < r.size(); ++k) doc.polygon(pts(r[k]), k == 0 ? "#b8e0b0" : "#fafafa", "#5a8f50");
  }
  for (const PlanPolygon& o : g.obstacles) doc.polygon(pts(o.vertices_m), "#999", "#555");
  for (const PlanRegion& r : d.covered_regions) {
    for (std::size_t k = 0; k < r.size(); ++k) doc.polygon(pts(r[k]), k == 0 ? "#0072B2" : "#fafafa", "none", 0.3);
  }
  for (const auto& reach : d.reach_regions) {
    auto p = pts(reach);
    p.push_back(p.front());
    doc.polyline(p, "#0072B2", 0.8, "4,3");
  }
  for (double px : g.posts_x_m) doc.line(X(px), Y(g.width_m), X(px), Y(g.width_m) - 6, "#444", 1.5);
  for (std::size_t i = 0; i < d.lines.size(); ++i) {
    const LineDesign& l = d.lines[i];
    doc.line(X(0), Y(l.y_m), X(g.length_m), Y(l.y_m), "#D55E00", 2);
    doc.rect(X(0) - 4, Y(l.y_m) - 4, 8, 8, "#222");
    doc.rect(X(g.length_m) - 4, Y(l.y_m) - 4, 8, 8, "#222");
    for (double s : l.supports_m) doc.circle(X(s), Y(l.y_m), 3.5, "#222");
    char label[160];
    if (l.cafes > 0) {
      std::snprintf(label, sizeof label, "line %zu: %d CAFEs, %.0f N/cable, %zu supports, sag %.1f mm", i, l.cafes,
                    l.pretension_N, l.supports_m.size(), 1000 * l.worst_sag_m);
    } else {
      std::snprintf(label, sizeof label, "line %zu: infeasible", i);
    }
    doc.text(X(0) + 6, Y(l.y_m) - 5, label, 10, "start", "#7a2e00");
  }
  // Worst-case sag profile of the line that sags most.
  std::size_t worst = 0;
  for (std::size_t i = 0; i < d.lines.size(); ++i) {
    if (d.lines[i].worst_sag_m > d.lines[worst].worst_sag_m) worst = i;
  }
  if (!d.lines.empty() && !d.lines[worst].profile_m.empty()) {
    const LineDesign& l = d.lines[worst];
    svg::Chart chart;
    chart.title = "worst-case sag, line " + std::to_string(worst) + " (" + std::to_string(l.cafes) + " CAFEs at the worst placement)";
    chart.x_label = "x along the line (m)";
    chart.y_label = "height (mm)";
    svg::Series taut{"taut string x kappa", {}, "", "", false};
    for (const auto& [x, z] : l.profile_m) taut.points.emplace_back(x, -1000 * z);
    svg::Series nodes{"elastic model (anchors, supports, CAFEs)", {}, "", "", true};
    for (const auto& [x, z] : l.elastic_nodes_m) nodes.points.emplace_back(x, -1000 * z);
    chart.series = {taut, nodes};
    chart.y_refs = {{-1000 * g.limits.max_sag_m, "sag limit"}, {0.0, "anchors"}};
    chart.draw(doc, margin, chart_top, W - 2 * margin - 260, chart_h);
  }
  return doc.str();
}

}  // namespace cafes
