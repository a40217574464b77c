#include "cafes/planner/motion/space_time_svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cafes/core/svg.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/scenario.hpp"

namespace cafes {

namespace {

std::string fixed(double x, int decimals) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

std::string tick_text(double v, double step) {
  const int decimals = step >= 1 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  return fixed(std::abs(v) < 1e-12 ? 0.0 : v, decimals);
}

/// The shared palette for the first ten CAFEs, then golden-angle hues so that every CAFE
/// of a long line keeps a colour of its own.
std::string cafe_colour(std::size_t i) {
  if (i < 10) return svg::colour(i);
  char buf[48];
  std::snprintf(buf, sizeof buf, "hsl(%.0f, 65%%, %d%%)", std::fmod(17.0 + 137.508 * static_cast<double>(i), 360.0),
                i % 2 ? 38 : 52);
  return buf;
}

}  // namespace

std::string space_time_svg(const Scenario& sc, const Schedule& s) {
  const double W = 1120, H = 640;
  const double left = 78, right = 210, top = 56, bottom = 58;
  const double pw = W - left - right, ph = H - top - bottom;
  svg::Document doc(W, H);

  double t_end = std::max(s.makespan_s, 1e-9);
  for (const CafeSchedule& c : s.cafes) {
    if (!c.trajectory.empty()) t_end = std::max(t_end, c.trajectory.back().t_s);
  }
  const auto xt = svg::nice_ticks(0, t_end, 8);
  const double tmax = std::max(t_end, xt.back());
  const double pad = 0.03 * (sc.rig.travel_max_m - sc.rig.travel_min_m);
  const auto yt = svg::nice_ticks(sc.rig.travel_min_m - pad, sc.rig.travel_max_m + pad, 7);
  const double ymin = std::min(sc.rig.travel_min_m - pad, yt.front());
  const double ymax = std::max(sc.rig.travel_max_m + pad, yt.back());
  auto X = [&](double t) { return left + t / tmax * pw; };
  auto Y = [&](double y) { return top + ph - (y - ymin) / (ymax - ymin) * ph; };
  auto clampY = [&](double y) { return std::clamp(y, top, top + ph); };

  // title
  std::string title = (s.scenario.empty() ? std::string("schedule") : s.scenario) + ": makespan " +
                      fixed(s.makespan_s, 1) + " s";
  if (s.lower_bound_s > 0) {
    title += ", lower bound " + fixed(s.lower_bound_s, 1) + " s";
    if (s.makespan_s > 0) title += " (gap " + fixed(100.0 * (s.makespan_s - s.lower_bound_s) / s.makespan_s, 1) + " %)";
  }
  if (!s.status.empty()) title += ", " + s.status;
  doc.text(left + pw / 2, 24, title, 15, "middle");
  doc.text(left + pw / 2, 42,
           std::to_string(s.cafes.size()) + " CAFEs, " + std::to_string(sc.tasks.size()) + " tasks, drive " +
               fixed(sc.rig.drive.speed_mps * 1000, 0) + " mm/s",
           11, "middle", "#555");

  // zones (tinted bands) and the travel range
  for (std::size_t c = 0; c < sc.cafes.size(); ++c) {
    if (!sc.cafes[c].has_zone) continue;
    const double y1 = Y(sc.cafes[c].zone_max_m), y2 = Y(sc.cafes[c].zone_min_m);
    doc.rect(left, y1, pw, y2 - y1, cafe_colour(c), "none", 0.07, "zone of " + sc.cafes[c].id);
  }
  // grid and axes
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double t : xt) {
    if (t > tmax + 1e-9) continue;
    doc.line(X(t), top, X(t), top + ph, "#e8e8e8");
    doc.text(X(t), top + ph + 16, tick_text(t, xstep), 11, "middle");
  }
  for (double y : yt) {
    if (y < ymin - 1e-12 || y > ymax + 1e-12) continue;
    doc.line(left, Y(y), left + pw, Y(y), "#e8e8e8");
    doc.text(left - 6, Y(y) + 4, tick_text(y, ystep), 11, "end");
  }
  for (double y : {sc.rig.travel_min_m, sc.rig.travel_max_m}) doc.line(left, Y(y), left + pw, Y(y), "#999", 1, "2,3");
  doc.text(left + 4, Y(sc.rig.travel_max_m) - 4, "travel range", 10, "start", "#777");
  if (s.makespan_s > 0) {
    doc.line(X(s.makespan_s), top, X(s.makespan_s), top + ph, "#B00020", 1.2, "6,4");
    doc.text(X(s.makespan_s) - 4, top + 12, "makespan", 10, "end", "#B00020");
  }
  doc.rect(left, top, pw, ph, "none", "#444");
  doc.text(left + pw / 2, H - 14, "time (s)", 12, "middle");
  doc.text(20, top + ph / 2, "position along the cable (m)", 12, "middle", "#222", -90);

  // dwells (under the trajectories)
  for (std::size_t c = 0; c < s.cafes.size(); ++c) {
    const int ci = sc.cafe_index(s.cafes[c].id);
    const double len = ci >= 0 ? sc.cafes[ci].length_m : 0.0;
    const std::string col = cafe_colour(ci >= 0 ? static_cast<std::size_t>(ci) : c);
    for (const ScheduledTask& e : s.cafes[c].tasks) {
      const double lo = std::min(e.position_m, e.end_position_m) - len / 2;
      const double hi = std::max(e.position_m, e.end_position_m) + len / 2;
      double y1 = Y(hi), y2 = Y(lo);
      if (y2 - y1 < 6) {
        const double mid = 0.5 * (y1 + y2);
        y1 = mid - 3, y2 = mid + 3;
      }
      const double x1 = X(e.start_s), w = std::max(1.0, X(e.end_s) - X(e.start_s));
      std::string tip = e.task + (e.phase.empty() ? "" : " (" + e.phase + ")") + " by " + s.cafes[c].id + ": " +
                        fixed(e.start_s, 2) + "-" + fixed(e.end_s, 2) + " s at " + fixed(e.position_m, 3) + " m";
      if (std::isfinite(e.sag_m)) tip += ", sag " + fixed(e.sag_m * 1000, 2) + " mm";
      doc.rect(x1, y1, w, y2 - y1, col, col, 0.45, tip);
      const std::string label = e.task + (e.phase == "pick" ? " ↑" : e.phase == "place" ? " ↓" : "");
      if (w > 6.5 * static_cast<double>(label.size()) + 4) {
        doc.text(x1 + w / 2, 0.5 * (y1 + y2) + 3.5, label, 10, "middle", "#111");
      }
    }
  }

  // trajectories: one segment per clamp state in effect
  for (std::size_t c = 0; c < s.cafes.size(); ++c) {
    const CafeSchedule& cs = s.cafes[c];
    const int ci = sc.cafe_index(cs.id);
    const std::string col = cafe_colour(ci >= 0 ? static_cast<std::size_t>(ci) : c);
    const double x0 = ci >= 0 ? sc.cafes[ci].position_m : (cs.trajectory.empty() ? 0 : cs.trajectory.front().position_m);
    // states in effect from each effect time
    std::vector<std::pair<double, ClampState>> changes{{0.0, ClampState::stationary}};
    for (const ClampCommand& k : cs.commands) changes.emplace_back(k.t_s + s.engage_delay_s, k.clamp);
    changes.emplace_back(tmax, ClampState::stationary);
    double t = 0, x = x0;
    auto pos = [&](double u) {
      // from the schedule's own knots (what it claims)
      const auto& kn = cs.trajectory;
      if (kn.empty()) return x0;
      if (u <= kn.front().t_s) return kn.front().position_m;
      if (u >= kn.back().t_s) return kn.back().position_m;
      const auto it = std::upper_bound(kn.begin(), kn.end(), u, [](double a, const Knot& b) { return a < b.t_s; });
      const Knot& b = *it;
      const Knot& a = *(it - 1);
      return b.t_s > a.t_s ? a.position_m + (b.position_m - a.position_m) * (u - a.t_s) / (b.t_s - a.t_s)
                           : b.position_m;
    };
    for (std::size_t i = 0; i + 1 < changes.size(); ++i) {
      const double a = std::max(t, changes[i].first), b = std::min(tmax, changes[i + 1].first);
      if (b <= a) continue;
      const ClampState st = changes[i].second;
      // sample the segment at the knots inside it so the drawing follows the trajectory exactly
      std::vector<std::pair<double, double>> pts{{X(a), clampY(Y(pos(a)))}};
      for (const Knot& k : cs.trajectory) {
        if (k.t_s > a && k.t_s < b) pts.emplace_back(X(k.t_s), clampY(Y(k.position_m)));
      }
      pts.emplace_back(X(b), clampY(Y(pos(b))));
      if (st == ClampState::stationary) {
        doc.polyline(pts, col, 1.0);
      } else {
        doc.polyline(pts, col, 2.4, st == ClampState::lower ? "7,4" : "");
      }
      t = b;
      x = pos(b);
    }
    (void)x;
    // command instants as small ticks on the trajectory
    for (const ClampCommand& k : cs.commands) {
      const double te = k.t_s + s.engage_delay_s;
      if (te > tmax) continue;
      doc.circle(X(te), clampY(Y(pos(te))), 2.0, "white", col);
    }
  }

  // legend
  const double lx = left + pw + 16;
  double ly = top + 6;
  doc.text(lx, ly + 4, "CAFEs", 12, "start", "#222");
  ly += 18;
  const std::size_t shown = std::min<std::size_t>(s.cafes.size(), 16);
  for (std::size_t c = 0; c < shown; ++c) {
    const int ci = sc.cafe_index(s.cafes[c].id);
    const std::string col = cafe_colour(ci >= 0 ? static_cast<std::size_t>(ci) : c);
    doc.line(lx, ly, lx + 24, ly, col, 3);
    std::size_t tasks = 0;
    for (const ScheduledTask& e : s.cafes[c].tasks) tasks += e.phase == "place" ? 0 : 1;
    std::string label = s.cafes[c].id + " (" + std::to_string(tasks) + (tasks == 1 ? " task)" : " tasks)");
    doc.text(lx + 30, ly + 4, label, 11);
    ly += 16;
  }
  if (shown < s.cafes.size()) {
    doc.text(lx, ly + 4, "... and " + std::to_string(s.cafes.size() - shown) + " more", 11, "start", "#555");
    ly += 16;
  }
  ly += 10;
  doc.text(lx, ly + 4, "clamp in effect", 12, "start", "#222");
  ly += 18;
  doc.line(lx, ly, lx + 24, ly, "#444", 2.4);
  doc.text(lx + 30, ly + 4, "upper strand (+v)", 11);
  ly += 16;
  doc.line(lx, ly, lx + 24, ly, "#444", 2.4, "7,4");
  doc.text(lx + 30, ly + 4, "lower strand (-v)", 11);
  ly += 16;
  doc.line(lx, ly, lx + 24, ly, "#444", 1.0);
  doc.text(lx + 30, ly + 4, "stationary cable", 11);
  ly += 16;
  doc.circle(lx + 12, ly, 2.5, "white", "#444");
  doc.text(lx + 30, ly + 4, "clamp switch (effect)", 11);
  ly += 16;
  doc.rect(lx, ly - 6, 24, 12, "#444", "#444", 0.45);
  doc.text(lx + 30, ly + 4, "task dwell (body length)", 11);
  ly += 16;
  doc.text(lx, ly + 4, "pick ↑ / place ↓: carry", 11, "start", "#555");
  return doc.str();
}

}  // namespace cafes
