#include "cafes/planner/design/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>

#include <nlohmann/json.hpp>

#include "cafes/core/format.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/core/svg.hpp"
#include "cafes/core/version.hpp"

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
          {"pretension_per_cable_N", r.feasible ? nlohmann::json(r.pretension_N) : nlohmann::json(nullptr)},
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
                     {"pretension_per_cable_N", l.pretension_N},
                     {"cafes", l.cafes},
                     {"worst_sag_m", l.worst_sag_m},
                     {"max_tension_per_cable_N", l.max_tension_per_cable_N},
                     {"anchor_load_total_N", l.anchor_load_total_N},
                     {"worst_placement_m", l.worst_placement_m},
                     {"analytic_worst",
                      {{"placement_m", l.analytic_placement_m},
                       {"elastic_sag_m", l.analytic_elastic_sag_m},
                       {"taut_string_sag_m", l.taut_worst_sag_m}}},
                     {"calibration", {{"kappa_sag", l.kappa_sag}, {"kappa_tension", l.kappa_tension}}},
                     {"clamp", {{"required_force_N", l.clamp_required_N}, {"holding_force_N", l.clamp_holding_N}}},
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
  nlohmann::json lost = nlohmann::json::array();
  for (const CoverageLoss& l : d.lost_coverage) {
    lost.push_back({{"bed", l.bed}, {"obstacles", l.obstacles}, {"area_m2", l.area_m2}, {"y_m", {l.y_from_m, l.y_to_m}}});
  }
  nlohmann::json j = {
      {"format", "cafes.design/3"},
      {"generator", generator()},
      {"greenhouse", g.name},
      {"status", d.feasible ? "optimal" : "infeasible"},
      {"placement", to_string(d.placement)},
      {"seed", g.seed},
      {"lines", lines},
      {"coverage", d.coverage},
      {"bed_area_m2", d.bed_area_m2},
      {"covered_area_m2", d.covered_area_m2},
      {"lost_coverage", lost},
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

namespace {

int count(const JsonView& v) { return static_cast<int>(v.integer(0, 1000000000)); }

/// A member the format requires that may be null: absent is refused, null is nullopt.
std::optional<JsonView> nullable(const JsonView& v, const char* key) {
  if (!v.json().contains(key)) v.at(key);  // throws: missing required field
  return v.find(key);
}

double number_or_zero(const JsonView& v, const char* key) {
  const auto x = nullable(v, key);
  return x ? x->number() : 0.0;
}

DesignConstraint constraint_from_json(const JsonView& v) {
  v.expect_object();
  DesignConstraint c;
  c.name = v.at("name").string();
  c.unit = v.at("unit").string();
  c.value = v.number("value");
  c.limit = v.number("limit");
  c.slack = v.number("slack");
  c.binding = v.at("binding").boolean();
  if (const auto m = nullable(v, "multiplier")) c.multiplier = m->non_negative();
  v.at("multiplier_unit").string();
  if (const auto s = v.find("saving_per_mm")) s->number();
  return c;
}

TradeOffRow row_from_json(const JsonView& v) {
  v.expect_object();
  TradeOffRow r;
  r.cafes = count(v.at("cafes"));
  r.supports = count(v.at("supports"));
  r.max_span_m = v.number("max_span_m");
  r.feasible = v.at("feasible").boolean();
  r.pretension_N = number_or_zero(v, "pretension_per_cable_N");
  r.worst_sag_m = number_or_zero(v, "worst_sag_m");
  r.cost = number_or_zero(v, "cost");
  r.status = v.at("status").string();
  return r;
}

std::vector<double> numbers_at(const JsonView& v, const char* key) {
  const JsonView a = v.at(key);
  a.expect_array();
  return a.numbers();
}

LineDesign line_from_json(const JsonView& l) {
  l.expect_object();
  LineDesign line;
  line.y_m = l.number("y_m");
  line.supports_m = numbers_at(l, "supports_m");
  line.cafes = count(l.at("cafes"));
  line.pretension_N = line.cafes > 0 ? l.positive("pretension_per_cable_N") : l.non_negative("pretension_per_cable_N");
  line.worst_sag_m = l.non_negative("worst_sag_m");
  line.max_tension_per_cable_N = l.non_negative("max_tension_per_cable_N");
  line.anchor_load_total_N = l.non_negative("anchor_load_total_N");
  line.worst_placement_m = numbers_at(l, "worst_placement_m");
  const JsonView a = l.at("analytic_worst");
  a.expect_object();
  line.analytic_placement_m = numbers_at(a, "placement_m");
  line.analytic_elastic_sag_m = a.number("elastic_sag_m");
  line.taut_worst_sag_m = a.number("taut_string_sag_m");
  const JsonView k = l.at("calibration");
  k.expect_object();
  line.kappa_sag = k.number("kappa_sag");
  line.kappa_tension = k.number("kappa_tension");
  const JsonView c = l.at("clamp");
  c.expect_object();
  line.clamp_required_N = c.number("required_force_N");
  line.clamp_holding_N = c.number("holding_force_N");
  const JsonView w = l.at("work");
  w.expect_object();
  line.area_m2 = w.number("area_m2");
  line.tasks_per_day = w.number("tasks_per_day");
  line.work_time_per_cafe_s = w.number("time_per_cafe_s");
  line.min_cafes = static_cast<double>(w.at("min_cafes").integer(0, 9007199254740991LL));
  if (const auto d = nullable(w, "planned_day")) {
    d->expect_object();
    line.day.tasks = count(d->at("tasks"));
    line.day.status = d->at("status").string();
    d->at("status").require(line.day.status == "optimal" || line.day.status == "feasible",
                            "expected \"optimal\" or \"feasible\", got \"" + line.day.status + "\"");
    line.day.makespan_s = d->non_negative("makespan_s");
    line.day.lower_bound_s = d->non_negative("lower_bound_s");
    line.cafes_added = count(d->at("cafes_added"));
    line.day.evaluations = d->at("evaluations").integer(0, 9007199254740991LL);
  }
  line.cost = l.number("cost");
  const JsonView b = l.at("cost_breakdown");
  b.expect_object();
  line.cost_cafes = b.number("cafes");
  line.cost_supports = b.number("supports");
  line.cost_anchors = b.number("anchors");
  line.cost_fixed = b.number("line_fixed");
  line.cost_cable = b.number("cable");
  for (const JsonView& x : l.at("constraints").items()) line.constraints.push_back(constraint_from_json(x));
  for (const JsonView& x : l.at("trade_off").items()) line.trade_off.push_back(row_from_json(x));
  const JsonView ip = l.at("ipopt");
  ip.expect_object();
  line.ipopt_status = ip.at("status").string();
  line.ipopt_iterations = count(ip.at("iterations"));
  const JsonView nl = l.at("nlopt");
  nl.expect_object();
  line.nlopt_result = nl.at("result").string();
  line.nlopt_evaluations = count(nl.at("evaluations"));
  return line;
}

std::string one_of(const JsonView& v, std::initializer_list<const char*> values) {
  const std::string s = v.string();
  std::string list;
  for (const char* x : values) {
    if (s == x) return s;
    list += std::string(list.empty() ? "" : " or ") + "\"" + x + "\"";
  }
  v.fail("expected " + list + ", got \"" + s + "\"");
}

}  // namespace

DesignResult design_from_json(const JsonView& v) {
  v.expect_format("cafes.design/3");
  DesignResult d;
  v.at("generator").string();
  d.name = v.at("greenhouse").string();
  d.feasible = one_of(v.at("status"), {"optimal", "infeasible"}) == "optimal";
  d.placement = one_of(v.at("placement"), {"worst", "even"}) == "even" ? Placement::even : Placement::worst;
  v.at("seed").integer(0, std::numeric_limits<long long>::max());
  for (const JsonView& l : v.at("lines").items()) d.lines.push_back(line_from_json(l));
  d.coverage = v.at("coverage").number_in(0, 1);
  d.bed_area_m2 = v.number("bed_area_m2");
  d.covered_area_m2 = v.number("covered_area_m2");
  for (const JsonView& x : v.at("lost_coverage").items()) {
    x.expect_object();
    CoverageLoss loss;
    loss.bed = x.at("bed").string();
    for (const JsonView& o : x.at("obstacles").items()) loss.obstacles.push_back(o.string());
    loss.area_m2 = x.positive("area_m2");
    const JsonView y = x.at("y_m");
    y.require(y.is_array() && y.size() == 2, "expected [from, to] in m");
    loss.y_from_m = y.at(0).number();
    loss.y_to_m = y.at(1).number();
    d.lost_coverage.push_back(std::move(loss));
  }
  d.cost = v.number("cost");
  for (const JsonView& x : v.at("constraints").items()) d.constraints.push_back(constraint_from_json(x));
  // The whole table: every line's rows, each with its line.
  for (const JsonView& x : v.at("trade_off").items()) {
    row_from_json(x);
    x.at("line").integer(0, static_cast<long long>(d.lines.size()) - 1);
  }
  v.at("multiplier_convention").string();
  const JsonView solver = v.at("solver");
  solver.expect_object();
  const JsonView ip = solver.at("ipopt");
  ip.expect_object();
  d.ipopt_status = ip.at("status").string();
  d.ipopt_solves = count(ip.at("solves"));
  d.ipopt_failures = count(ip.at("failures"));
  const JsonView nl = solver.at("nlopt");
  nl.expect_object();
  nl.at("algorithm").string();
  d.nlopt_evaluations = count(nl.at("evaluations"));
  if (const auto inf = v.find("infeasible")) {
    inf->expect_object();
    d.failed_constraint = inf->at("constraint").string();
    d.failed_line = static_cast<int>(inf->at("line").integer(-1, 1000000000));
    d.reason = inf->at("reason").string();
  }
  v.expect_all_read();
  return d;
}

std::string design_svg(const Greenhouse& g, const DesignResult& d) {
  // Plan view legend (its width sets the plan's width).
  const std::string bed_fill = "#b8e0b0", bed_edge = "#5a8f50", obstacle_fill = "#999999", obstacle_edge = "#555555";
  const std::string reach = "#0072b2", line_colour = "#d55e00", post_colour = "#bbbbbb";
  constexpr double kCoveredOpacity = 0.3;
  svg::Legend legend;
  legend.heading("plan");
  bool supports = false;
  for (const LineDesign& l : d.lines) supports = supports || !l.supports_m.empty();
  legend.box("crop bed out of reach", bed_fill, bed_edge);
  legend.box("crop bed within the arms' reach",
             svg::to_hex(svg::mix(svg::parse_colour(reach), svg::parse_colour(bed_fill), kCoveredOpacity)), bed_edge);
  const std::string wall_fill = "#4d4d4d", wall_edge = "#111111";
  bool work_obstacles = false, line_obstacles = false;
  for (const Obstacle& o : g.obstacles) (o.blocks == Blocks::line ? line_obstacles : work_obstacles) = true;
  if (work_obstacles) legend.box("obstacle (a line may pass over it)", obstacle_fill, obstacle_edge);
  if (line_obstacles) legend.box("obstacle no line may cross", wall_fill, wall_edge);
  legend.line("reach of a line (arm " + fmt("%g", g.cafe.reach_m) + " m)", reach, 0.8, "4,3");
  legend.line("CAFE line (cables)", line_colour, 2);
  legend.square("end anchor", "#222222");
  if (supports) legend.circle("intermediate support", "#222222");
  if (!g.posts_x_m.empty()) legend.line("post (a support may stand here)", post_colour, 1, "1,3");

  const double W = 1100, margin_l = 64, margin_r = legend.width() + 40, top = 48;
  const double plan_w = W - margin_l - margin_r;
  double sx = plan_w / g.length_m, sy = sx;
  bool exaggerated = false;
  if (g.width_m * sy < 120) {
    sy = 120 / g.width_m;
    exaggerated = true;
  }
  if (g.width_m * sy > 420) sy = sx = std::min(sx, 420 / g.width_m);
  const double plan_h = g.width_m * sy;
  const svg::Box plan{margin_l, top, margin_l + g.length_m * sx, top + plan_h};
  const double chart_top = plan.y1 + 56, chart_h = 340;
  svg::Document doc(W, chart_top + chart_h + 16);
  auto X = [&](double x) { return plan.x0 + x * sx; };
  auto Y = [&](double y) { return plan.y1 - y * sy; };  // y up in the plan
  auto pts = [&](const std::vector<PlanPoint>& p) {
    std::vector<std::pair<double, double>> out;
    for (const auto& [x, y] : p) out.emplace_back(X(x), Y(y));
    return out;
  };
  doc.text(margin_l, 24,
           g.name + ": " + count_of(static_cast<long long>(d.lines.size()), "line") + ", coverage " +
               fmt("%.1f", 100 * d.coverage) + " % of " + fmt("%.1f", d.bed_area_m2) + " m² of beds, cost " +
               fmt("%.0f", d.cost) + " (" + (d.feasible ? "optimal" : "infeasible") + ")",
           14);
  if (exaggerated) {
    doc.text(margin_l, 40, "plan view, y stretched " + fmt("%.1f", sy / sx) + "× for legibility", 11, "start", "#555555");
  }

  // Axes of the plan (m).
  const svg::Axis xa = svg::nice_axis(0, g.length_m, 10, 0, false), ya = svg::nice_axis(0, g.width_m, 5, 0, false);
  for (double t : xa.ticks) {
    doc.line(X(t), plan.y1, X(t), plan.y1 + 4, "#444444");
    doc.text(X(t), plan.y1 + 16, xa.label(t), 11, "middle");
  }
  for (double t : ya.ticks) {
    doc.line(plan.x0 - 4, Y(t), plan.x0, Y(t), "#444444");
    doc.text(plan.x0 - 7, Y(t) + 4, ya.label(t), 11, "end");
  }
  doc.text(0.5 * (plan.x0 + plan.x1), plan.y1 + 32, "x along the lines (m)", 12, "middle");
  doc.text(margin_l - 40, 0.5 * (plan.y0 + plan.y1), "y (m)", 12, "middle", "#222222", -90);

  doc.begin_clip(plan);
  doc.rect(plan.x0, plan.y0, plan.width(), plan.height(), "#fafafa");
  for (double px : g.posts_x_m) doc.line(X(px), plan.y0, X(px), plan.y1, post_colour, 1, "1,3");
  for (const PlanRegion& r : d.bed_regions) {
    for (std::size_t k = 0; k < r.size(); ++k) doc.polygon(pts(r[k]), k == 0 ? bed_fill : "#fafafa", bed_edge);
  }
  for (const Obstacle& o : g.obstacles) {
    const bool wall = o.blocks == Blocks::line;
    doc.polygon(pts(o.vertices_m), wall ? wall_fill : obstacle_fill, wall ? wall_edge : obstacle_edge, 1.0, o.id);
  }
  for (const PlanRegion& r : d.covered_regions) {
    for (std::size_t k = 0; k < r.size(); ++k) doc.polygon(pts(r[k]), k == 0 ? reach : "#fafafa", "none", kCoveredOpacity);
  }
  for (const auto& region : d.reach_regions) {
    auto p = pts(region);
    p.push_back(p.front());
    doc.polyline(p, reach, 0.8, "4,3");
  }
  svg::LabelPlacer placer(plan.inflated(-1));
  for (const PlanPolygon& o : g.obstacles) {
    svg::Box b{plan.x1, plan.y1, plan.x0, plan.y0};
    for (const auto& [x, y] : pts(o.vertices_m)) b = {std::min(b.x0, x), std::min(b.y0, y), std::max(b.x1, x), std::max(b.y1, y)};
    placer.add_box(b);
  }
  for (const LineDesign& l : d.lines) {
    doc.line(X(0), Y(l.y_m), X(g.length_m), Y(l.y_m), line_colour, 2);
    placer.add_segment(X(0), Y(l.y_m), X(g.length_m), Y(l.y_m), 1.5);
    for (double x : {0.0, g.length_m}) {
      doc.rect(X(x) - 4, Y(l.y_m) - 4, 8, 8, "#222222");
      placer.add_box(svg::Box{X(x), Y(l.y_m), X(x), Y(l.y_m)}.inflated(5));
    }
    for (double s : l.supports_m) {
      doc.circle(X(s), Y(l.y_m), 3.5, "#222222");
      placer.add_box(svg::Box{X(s), Y(l.y_m), X(s), Y(l.y_m)}.inflated(4.5));
    }
  }
  // One label per line, just above it (or below), clear of supports, anchors, obstacles.
  for (std::size_t i = 0; i < d.lines.size(); ++i) {
    const LineDesign& l = d.lines[i];
    const std::string text =
        l.cafes > 0 ? "line " + std::to_string(i) + ": " + count_of(l.cafes, "CAFE") + ", " +
                          count_of(static_cast<long long>(l.supports_m.size()), "support") + ", " +
                          fmt("%.0f", l.pretension_N) + " N per cable, worst sag " + fmt("%.1f", 1000 * l.worst_sag_m) + " mm"
                    : "line " + std::to_string(i) + ": infeasible";
    const svg::Box chip = svg::label_box(0, 0, text, 10);
    std::vector<svg::Box> cands;
    for (double f : {0.0, 0.5, 1.0, 0.25, 0.75}) {
      const double cx = plan.x0 + 8 + chip.width() / 2 + f * (plan.width() - 16 - chip.width());
      for (double side : {-1.0, 1.0}) cands.push_back(svg::label_box(cx, Y(l.y_m) + side * (5 + chip.height() / 2), text, 10));
    }
    if (const auto k = placer.place(cands)) doc.label(cands[*k], text, 10, "#7a2e00", "#ffffff");
  }
  doc.end_group();
  doc.frame(plan);
  legend.draw(doc, plan.x1 + 20, plan.y0);

  // Sag profile of the line that sags most, at its worst placement, as the elastic model
  // computes it: its nodes and the cable's own sag between them.
  std::size_t worst = 0;
  for (std::size_t i = 0; i < d.lines.size(); ++i) {
    if (d.lines[i].worst_sag_m > d.lines[worst].worst_sag_m) worst = i;
  }
  if (!d.lines.empty() && !d.lines[worst].elastic_profile_m.empty()) {
    const LineDesign& l = d.lines[worst];
    svg::Chart chart;
    chart.title = "sag of line " + std::to_string(worst) + " with its " + count_of(l.cafes, "CAFE") +
                  " at the worst placement (elastic model)";
    chart.x_label = "x along the line (m)";
    chart.y_label = "cable height (mm, 0 = anchor line)";
    chart.x_range = std::pair(0.0, g.length_m);
    svg::Series cable{"cable (nodes + own weight between)", {}, line_colour, "", false, 2.0};
    for (const auto& [x, z] : l.elastic_profile_m) cable.points.emplace_back(x, -1000 * z);
    svg::Series taut{"design estimate (taut string × κ)", {}, "#7f7f7f", "5,3", false, 1.2};
    for (const auto& [x, z] : l.profile_m) taut.points.emplace_back(x, -1000 * z);
    svg::Series pins{"anchor / support", {}, "#222222", "", true, 0};
    svg::Series loads{"CAFE", {}, line_colour, "", true, 0};
    pins.line = loads.line = false;
    for (const auto& [x, z] : l.elastic_nodes_m) {
      bool pinned = x <= 1e-9 || x >= g.length_m - 1e-9;
      for (double s : l.supports_m) pinned = pinned || std::abs(x - s) <= 1e-6;
      (pinned ? pins : loads).points.emplace_back(x, -1000 * z);
    }
    chart.series = {cable, taut, pins, loads};
    chart.y_refs = {{-1000 * g.limits.max_sag_m, "sag limit " + fmt("%g", 1000 * g.limits.max_sag_m) + " mm"}};
    chart.draw(doc, 0, chart_top, W, chart_h);
  }
  return doc.str();
}

}  // namespace cafes
