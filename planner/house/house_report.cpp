#include "cafes/planner/house/house_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cafes/core/svg.hpp"
#include "cafes/planner/design/coverage.hpp"

namespace cafes {

namespace {

nlohmann::json number_or_null(bool given, double x) { return given ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json line_json(const HouseLine& l) {
  const LinePlan& r = l.result;
  const bool verified = r.verified();
  nlohmann::json j = {
      {"line", l.index},
      {"y_m", l.y_m},
      {"cafes", l.cafes},
      {"status", l.status()},
      {"reason", r.plan.reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.plan.reason)},
      {"tasks", l.tasks.size()},
      {"work_s", l.work_s},
      {"utilisation", l.utilisation()},
      {"makespan_s", number_or_null(verified, verified ? r.schedule->makespan_s : 0)},
      {"lower_bound_s", r.plan.lower_bound_s},
      {"scenario", l.scenario},
      {"schedule", verified ? schedule_to_json(*r.schedule) : nlohmann::json(nullptr)},
      {"verification", r.schedule && !verified ? verification_to_json(r.scenario, r.violations)
                                               : nlohmann::json(nullptr)}};
  return j;
}

}  // namespace

nlohmann::json house_schedule_to_json(const HouseTasks& house, const HousePlan& plan) {
  nlohmann::json lines = nlohmann::json::array();
  std::size_t planned = 0;
  for (const HouseLine& l : plan.lines) {
    lines.push_back(line_json(l));
    if (l.result.verified()) planned += l.tasks.size();
  }
  nlohmann::json unassigned = nlohmann::json::array();
  for (const Unassigned& u : plan.assignment.unassigned) {
    const HouseTask& t = house.tasks[u.task];
    unassigned.push_back({{"task", t.id}, {"x_m", t.x_m}, {"y_m", t.y_m}, {"reason", u.reason}});
  }
  return {{"format", "cafes.house-schedule/1"},
          {"name", house.name},
          {"greenhouse", house.greenhouse.name},
          {"status", plan.complete() ? "complete" : "incomplete"},
          {"makespan_s", plan.makespan_s},
          {"tasks",
           {{"total", house.tasks.size()},
            {"planned", planned},
            {"unassigned", plan.assignment.unassigned.size()},
            {"on_unplanned_lines", house.tasks.size() - planned - plan.assignment.unassigned.size()}}},
          {"options", {{"time_limit_s", plan.time_limit_s}, {"effort", plan.effort}, {"seed", house.options.seed}}},
          {"lines", lines},
          {"unassigned", unassigned}};
}

namespace {

/// Utilisation 0..1 on a light-yellow → dark-red ramp.
std::string utilisation_colour(double u) {
  static const int stops[][3] = {{255, 255, 204}, {254, 204, 92}, {253, 141, 60}, {227, 26, 28}, {128, 0, 38}};
  const double s = std::clamp(u, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(s));
  const double f = s - i;
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(stops[i][0] + f * (stops[i + 1][0] - stops[i][0])),
                static_cast<int>(stops[i][1] + f * (stops[i + 1][1] - stops[i][1])),
                static_cast<int>(stops[i][2] + f * (stops[i + 1][2] - stops[i][2])));
  return buf;
}

}  // namespace

std::string house_svg(const HouseTasks& house, const HousePlan& plan) {
  const Greenhouse& g = house.greenhouse;
  const double W = 1100, margin = 40, label_w = 300, plan_w = W - 2 * margin - label_w;
  double sx = plan_w / g.length_m, sy = sx;
  bool exaggerated = false;
  if (g.width_m * sy < 160) sy = 160 / g.width_m, exaggerated = true;
  if (g.width_m * sy > 700) sy = 700 / g.width_m, exaggerated = sy != sx;
  const double plan_h = g.width_m * sy, top = margin + 20;
  const double legend_y = top + plan_h + 30;
  svg::Document doc(W, legend_y + 60);
  auto X = [&](double x) { return margin + x * sx; };
  auto Y = [&](double y) { return top + (g.width_m - y) * sy; };  // y up in the plan
  auto pts = [&](const std::vector<PlanPoint>& p) {
    std::vector<std::pair<double, double>> out;
    for (const auto& [x, y] : p) out.emplace_back(X(x), Y(y));
    return out;
  };
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: %zu tasks on %zu lines, %zu unassigned; house makespan %.0f s (%s)%s",
                (house.name.empty() ? g.name : house.name).c_str(), house.tasks.size(), plan.lines.size(),
                plan.assignment.unassigned.size(), plan.makespan_s, plan.complete() ? "complete" : "incomplete",
                exaggerated ? "; y scale exaggerated" : "");
  doc.text(margin, 26, buf, 14);
  doc.rect(X(0), Y(g.width_m), g.length_m * sx, plan_h, "#fafafa", "#444");
  const BedGeometry beds(g);
  for (const PlanRegion& r : beds.regions()) {
    for (std::size_t k = 0; k < r.size(); ++k) doc.polygon(pts(r[k]), k == 0 ? "#d9ecd4" : "#fafafa", "#7fa876");
  }
  for (const PlanPolygon& o : g.obstacles) doc.polygon(pts(o.vertices_m), "#9a9a9a", "#555");
  // Lines, coloured by utilisation, with their labels at the right.
  for (const HouseLine& l : plan.lines) {
    const double y = Y(l.y_m);
    doc.line(X(0), y, X(g.length_m), y, utilisation_colour(l.utilisation()), 3.5);
    doc.rect(X(0) - 4, y - 4, 8, 8, "#222");
    doc.rect(X(g.length_m) - 4, y - 4, 8, 8, "#222");
    for (double s : house.design.lines[l.index].supports_m) doc.circle(X(s), y, 3, "#222");
    const bool ok = l.result.verified();
    std::snprintf(buf, sizeof buf, "line %zu: %d CAFEs, %zu tasks, %s", l.index, l.cafes, l.tasks.size(),
                  ok ? "" : l.status().c_str());
    std::string label = buf;
    if (ok) {
      std::snprintf(buf, sizeof buf, "%.0f s, %.0f %% busy", l.result.schedule->makespan_s, 100 * l.utilisation());
      label += buf;
    }
    doc.circle(X(g.length_m) + 18, y, 5, svg::colour(l.index));
    doc.text(X(g.length_m) + 28, y + 4, label, 11, "start", ok ? "#222" : "#b00020");
  }
  // Tasks: dots in their line's colour, unassigned ones as red crosses.
  for (std::size_t t = 0; t < house.tasks.size(); ++t) {
    const int l = plan.assignment.line[t];
    if (l >= 0) doc.circle(X(house.tasks[t].x_m), Y(house.tasks[t].y_m), 1.8, svg::colour(l));
  }
  for (const Unassigned& u : plan.assignment.unassigned) {
    const double x = X(house.tasks[u.task].x_m), y = Y(house.tasks[u.task].y_m);
    doc.line(x - 4, y - 4, x + 4, y + 4, "#d00000", 2);
    doc.line(x - 4, y + 4, x + 4, y - 4, "#d00000", 2);
  }
  // Legend: the utilisation ramp, the marks.
  doc.text(margin, legend_y, "line utilisation (work / (CAFEs x makespan)):", 11);
  for (int k = 0; k < 50; ++k) doc.rect(margin + 250 + 4 * k, legend_y - 10, 4, 12, utilisation_colour(k / 49.0));
  doc.text(margin + 250, legend_y + 16, "0 %", 10, "middle");
  doc.text(margin + 450, legend_y + 16, "100 %", 10, "middle");
  doc.circle(margin + 520, legend_y - 4, 3, svg::colour(0));
  doc.text(margin + 530, legend_y, "task (colour of its line)", 11);
  doc.line(margin + 696, legend_y - 8, margin + 704, legend_y, "#d00000", 2);
  doc.line(margin + 696, legend_y, margin + 704, legend_y - 8, "#d00000", 2);
  doc.text(margin + 712, legend_y, "unassigned task", 11);
  doc.rect(margin + 820, legend_y - 10, 12, 12, "#9a9a9a", "#555");
  doc.text(margin + 838, legend_y, "obstacle", 11);
  return doc.str();
}

}  // namespace cafes
