#include "cafes/planner/motion/space_time_svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <unordered_map>

#include "cafes/core/format.hpp"
#include "cafes/core/svg.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/scenario.hpp"

namespace cafes {

namespace {

using Points = std::vector<std::pair<double, double>>;

constexpr double kLabelSize = 10;
constexpr double kBarOpacity = 0.45;
constexpr double kZoneOpacity = 0.08;
constexpr const char* kSupportColour = "#8c6d46";
constexpr const char* kMakespanColour = "#b00020";
constexpr const char* kMirrorColour = "#7f7f7f";
constexpr std::size_t kLegendCafes = 16;
constexpr double kWidth = 1120, kHeight = 640, kLeft = 78, kTop = 56, kMinRight = 180;  // px
constexpr double kSwitchSpacing = 6;  // px: fewer switch marks per CAFE than frame width / this

/// One drawn dwell bar: a task entry or, in dense plans, several entries of one CAFE
/// that fall within a pixel of each other.
struct Bar {
  svg::Box box;
  std::size_t cafe = 0;      ///< index into Schedule::cafes
  std::size_t first = 0;     ///< first entry (index into the CAFE's tasks)
  std::size_t count = 0;     ///< entries merged
  double start_s = 0, end_s = 0;
};

/// A piecewise-linear position lookup on a trajectory's knots.
double position_at(const std::vector<Knot>& kn, double fallback, double u) {
  if (kn.empty()) return fallback;
  if (u <= kn.front().t_s) return kn.front().position_m;
  if (u >= kn.back().t_s) return kn.back().position_m;
  const auto it = std::upper_bound(kn.begin(), kn.end(), u, [](double a, const Knot& b) { return a < b.t_s; });
  const Knot& b = *it;
  const Knot& a = *(it - 1);
  return b.t_s > a.t_s ? a.position_m + (b.position_m - a.position_m) * (u - a.t_s) / (b.t_s - a.t_s) : b.position_m;
}

/// Appends p to a pixel polyline unless it is within a fraction of a pixel of the last point.
void add_point(Points& pts, double x, double y) {
  if (!pts.empty() && std::abs(pts.back().first - x) < 0.3 && std::abs(pts.back().second - y) < 0.3) return;
  pts.emplace_back(x, y);
}

}  // namespace

std::string space_time_svg(const Scenario& sc, const Schedule& s) {
  const std::size_t n = s.cafes.size();
  // Colour and body of each schedule CAFE (by its scenario index when it has one).
  std::vector<std::string> col(n);
  std::vector<double> body(n, 0.0);
  double max_body = 0;
  for (std::size_t c = 0; c < n; ++c) {
    const int ci = sc.cafe_index(s.cafes[c].id);
    col[c] = svg::colour(ci >= 0 ? static_cast<std::size_t>(ci) : c);
    body[c] = ci >= 0 ? sc.cafes[ci].length_m : 0.0;
    max_body = std::max(max_body, body[c]);
  }

  // Task lookup by id (Scenario::task_index is a linear search).
  std::unordered_map<std::string, const TaskSpec*> task_by_id;
  bool has_carry = false, has_mirror = false;
  for (const TaskSpec& t : sc.tasks) {
    task_by_id.emplace(t.id, &t);
    has_carry = has_carry || t.kind == TaskKind::carry;
    has_mirror = has_mirror || t.kind == TaskKind::mirror;
  }
  auto is_mirror = [&](const std::string& id) {
    const auto it = task_by_id.find(id);
    return it != task_by_id.end() && it->second->kind == TaskKind::mirror;
  };
  // Distinct zones, each drawn once, tinted with the colour of its first CAFE.
  struct Zone {
    double lo, hi;
    std::string colour, members;
  };
  std::vector<Zone> zones;
  for (std::size_t c = 0; c < sc.cafes.size(); ++c) {
    if (!sc.cafes[c].has_zone) continue;
    auto it = std::find_if(zones.begin(), zones.end(), [&](const Zone& z) {
      return z.lo == sc.cafes[c].zone_min_m && z.hi == sc.cafes[c].zone_max_m;
    });
    if (it == zones.end()) {
      zones.push_back({sc.cafes[c].zone_min_m, sc.cafes[c].zone_max_m, svg::colour(c), sc.cafes[c].id});
    } else {
      it->members += ", " + sc.cafes[c].id;
    }
  }

  // Switch marks per CAFE, unless they come closer than kSwitchSpacing px on average
  // (they would only blot out its line); judged on the widest frame the legend allows.
  std::vector<bool> switch_marks(n);
  bool all_marks = true;
  for (std::size_t c = 0; c < n; ++c) {
    switch_marks[c] = static_cast<double>(s.cafes[c].commands.size()) * kSwitchSpacing <= kWidth - kLeft - kMinRight;
    all_marks = all_marks && switch_marks[c];
  }
  // The legend lists up to `cafes` CAFEs and each zone; fewer CAFEs, then one line for
  // all zones, when it would not fit beside the frame.
  auto make_legend = [&](std::size_t cafes, bool each_zone) {
    svg::Legend legend;
    legend.heading("CAFEs");
    for (std::size_t c = 0; c < std::min(n, cafes); ++c) {
      std::size_t tasks = 0;
      for (const ScheduledTask& e : s.cafes[c].tasks) tasks += e.phase == "place" ? 0 : 1;
      legend.line(s.cafes[c].id + " (" + count_of(static_cast<long long>(tasks), "task") + ")", col[c], 3);
    }
    if (n > cafes) legend.note("… and " + std::to_string(n - cafes) + " more");
    legend.heading("clamp in effect");
    legend.line("upper strand (+v)", "#444444", 2.4);
    legend.line("lower strand (−v)", "#444444", 2.4, "7,4");
    legend.line("stationary cable", "#444444", 1.0);
    legend.circle(all_marks ? "clamp switch (takes effect)" : "clamp switch (where sparse)", "white", "#444444");
    legend.heading("tasks");
    legend.box("dwell (bar = body length)", "#444444", "#444444", kBarOpacity);
    if (has_carry) {
      legend.glyph("carry: pick", "↑", "#222222");
      legend.glyph("carry: place", "↓", "#222222");
    }
    if (has_mirror) legend.box("↕ mirror move (about its centre)", kMirrorColour, kMirrorColour, 0.2);
    legend.heading("line");
    if (!sc.rig.supports_m.empty()) legend.line("support (cable pinned)", kSupportColour, 1.2, "8,3,2,3");
    if (each_zone) {
      for (const Zone& z : zones) {
        legend.box("zone of " + z.members + " (" + fmt("%.2f", z.lo) + "–" + fmt("%.2f", z.hi) + " m)", z.colour,
                   "none", 3 * kZoneOpacity);
      }
    } else if (!zones.empty()) {
      legend.box("zones of the CAFEs (hover a band)", "#444444", "none", 3 * kZoneOpacity);
    }
    legend.line("travel range", "#999999", 1, "2,3");
    legend.line("makespan", kMakespanColour, 1.2, "6,4");
    return legend;
  };
  svg::Legend legend = make_legend(kLegendCafes, true);
  for (std::size_t cafes = kLegendCafes; legend.height() > kHeight - kTop - 4 && cafes > 4; --cafes) {
    legend = make_legend(cafes, true);
  }
  if (legend.height() > kHeight - kTop - 4) legend = make_legend(4, false);

  const double W = kWidth, H = kHeight;
  const double left = kLeft, top = kTop, bottom = 58, right = std::max(kMinRight, legend.width() + 34);
  const svg::Box fr{left, top, W - right, H - bottom};
  svg::Document doc(W, H);

  double t_end = std::max(s.makespan_s, 1e-9);
  for (const CafeSchedule& c : s.cafes) {
    if (!c.trajectory.empty()) t_end = std::max(t_end, c.trajectory.back().t_s);
  }
  const svg::Axis xa = svg::nice_axis(0, t_end, 8);
  const double reach = 0.5 * max_body, span = sc.rig.travel_max_m - sc.rig.travel_min_m;
  const svg::Axis ya =
      svg::nice_axis(sc.rig.travel_min_m - reach, sc.rig.travel_max_m + reach, 7, 0.02 * span / (span + 2 * reach), false);
  const double tmax = xa.hi;
  auto X = [&](double t) { return fr.x0 + t / tmax * fr.width(); };
  auto Y = [&](double y) { return fr.y1 - (y - ya.lo) / (ya.hi - ya.lo) * fr.height(); };
  auto clampX = [&](double x) { return std::clamp(x, fr.x0, fr.x1); };
  auto clampY = [&](double y) { return std::clamp(y, fr.y0, fr.y1); };

  // The background under a point: white, then the zone tints.
  auto background_at = [&](double py) {
    svg::Rgb bg{1, 1, 1};
    for (const Zone& z : zones) {
      if (py >= Y(z.hi) && py <= Y(z.lo)) bg = svg::mix(svg::parse_colour(z.colour), bg, kZoneOpacity);
    }
    return bg;
  };

  // title
  std::string title = (s.scenario.empty() ? std::string("schedule") : s.scenario) + ": makespan " +
                      fmt("%.1f", s.makespan_s) + " s";
  if (s.lower_bound_s > 0) {
    title += ", lower bound " + fmt("%.1f", s.lower_bound_s) + " s";
    if (s.makespan_s > 0) title += " (gap " + fmt("%.1f", 100.0 * (s.makespan_s - s.lower_bound_s) / s.makespan_s) + " %)";
  }
  if (!s.status.empty()) title += ", " + s.status;
  doc.text(0.5 * (fr.x0 + fr.x1), 24, title, 15, "middle");

  // axes (outside the frame)
  for (double t : xa.ticks) doc.text(X(t), fr.y1 + 16, xa.label(t), 11, "middle");
  for (double y : ya.ticks) doc.text(fr.x0 - 6, Y(y) + 4, ya.label(y), 11, "end");
  doc.text(0.5 * (fr.x0 + fr.x1), H - 14, "time (s)", 12, "middle");
  doc.text(20, 0.5 * (fr.y0 + fr.y1), "position along the cable (m)", 12, "middle", "#222222", -90);

  doc.begin_clip(fr);
  doc.begin_group("class=\"plot\"");
  for (const Zone& z : zones) {
    const double y1 = clampY(Y(z.hi)), y2 = clampY(Y(z.lo));
    doc.rect(fr.x0, y1, fr.width(), y2 - y1, z.colour, "none", kZoneOpacity,
             "zone of " + z.members + ": " + fmt("%.3f", z.lo) + "–" + fmt("%.3f", z.hi) + " m");
  }
  for (double t : xa.ticks) doc.line(X(t), fr.y0, X(t), fr.y1, "#e8e8e8");
  for (double y : ya.ticks) doc.line(fr.x0, Y(y), fr.x1, Y(y), "#e8e8e8");
  for (double y : {sc.rig.travel_min_m, sc.rig.travel_max_m}) doc.line(fr.x0, Y(y), fr.x1, Y(y), "#999999", 1, "2,3");
  doc.begin_group("class=\"supports\"");
  for (double y : sc.rig.supports_m) {
    if (Y(y) >= fr.y0 && Y(y) <= fr.y1) doc.line(fr.x0, Y(y), fr.x1, Y(y), kSupportColour, 1.2, "8,3,2,3");
  }
  doc.end_group();

  svg::LabelPlacer placer(fr.inflated(-1));

  // Dwell bars (mirror moves apart), merged per CAFE where they fall within a pixel.
  std::vector<Bar> bars;
  std::vector<std::pair<std::size_t, std::size_t>> mirror_entries;  // (cafe, entry)
  for (std::size_t c = 0; c < n; ++c) {
    const auto& tasks = s.cafes[c].tasks;
    std::vector<std::size_t> order(tasks.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return tasks[a].start_s < tasks[b].start_s; });
    for (std::size_t k : order) {
      const ScheduledTask& e = tasks[k];
      if (is_mirror(e.task)) {
        mirror_entries.emplace_back(c, k);
        continue;
      }
      const double lo = std::min(e.position_m, e.end_position_m) - body[c] / 2;
      const double hi = std::max(e.position_m, e.end_position_m) + body[c] / 2;
      svg::Box b{clampX(X(e.start_s)), clampY(Y(hi)), clampX(X(e.end_s)), clampY(Y(lo))};
      if (b.width() < 1) b.x1 = std::min(fr.x1, b.x0 + 1), b.x0 = b.x1 - 1;
      if (b.height() < 4) {
        const double mid = std::clamp(0.5 * (b.y0 + b.y1), fr.y0 + 2, fr.y1 - 2);
        b.y0 = mid - 2, b.y1 = mid + 2;
      }
      // Merge with the CAFE's previous bar when one of them is too narrow to tell apart.
      if (!bars.empty() && bars.back().cafe == c && b.x0 - bars.back().box.x1 < 1.0 &&
          std::min(b.width(), bars.back().box.width()) < 3.0 && b.y0 < bars.back().box.y1 + 1 &&
          bars.back().box.y0 < b.y1 + 1) {
        Bar& last = bars.back();
        last.box = {last.box.x0, std::min(last.box.y0, b.y0), std::max(last.box.x1, b.x1), std::max(last.box.y1, b.y1)};
        last.count += 1;
        last.end_s = std::max(last.end_s, e.end_s);
        continue;
      }
      bars.push_back({b, c, k, 1, e.start_s, e.end_s});
    }
  }
  doc.begin_group("class=\"dwells\"");
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const Bar& b = bars[i];
    const ScheduledTask& e = s.cafes[b.cafe].tasks[b.first];
    std::string tip;
    if (b.count == 1) {
      tip = e.task + (e.phase.empty() ? "" : " (" + e.phase + ")") + " by " + s.cafes[b.cafe].id + ": " +
            fmt("%.2f", e.start_s) + "–" + fmt("%.2f", e.end_s) + " s at " + fmt("%.3f", e.position_m) + " m";
      if (std::isfinite(e.sag_m)) tip += ", sag " + fmt("%.2f", e.sag_m * 1000) + " mm";
    } else {
      tip = std::to_string(b.count) + " tasks by " + s.cafes[b.cafe].id + ", " + fmt("%.1f", b.start_s) + "–" +
            fmt("%.1f", b.end_s) + " s (zoom in: " + fmt("%.2f", tmax / fr.width()) + " s per pixel)";
    }
    if (i == 0 || bars[i - 1].cafe != b.cafe) {  // one style group per CAFE keeps dense files small
      if (i > 0) doc.end_group();
      doc.begin_group("fill=\"" + col[b.cafe] + "\" stroke=\"" + col[b.cafe] + "\" fill-opacity=\"0.45\"");
    }
    doc.rect(b.box.x0, b.box.y0, b.box.width(), b.box.height(), "", "none", 1.0, tip);
    placer.add_box(b.box, static_cast<int>(i));
  }
  if (!bars.empty()) doc.end_group();
  doc.end_group();

  // Mirror moves: the region between the two members, with the centre of symmetry.
  struct Mirror {
    std::string task;
    svg::Box box;
    int owner;
  };
  std::vector<Mirror> mirrors;
  doc.begin_group("class=\"mirrors\"");
  {
    std::map<std::string, std::vector<std::pair<std::size_t, std::size_t>>> by_task;
    for (const auto& ce : mirror_entries) by_task[s.cafes[ce.first].tasks[ce.second].task].push_back(ce);
    for (const auto& [task, members] : by_task) {
      const ScheduledTask& a = s.cafes[members.front().first].tasks[members.front().second];
      const ScheduledTask& b = s.cafes[members.back().first].tasks[members.back().second];
      const double x1 = clampX(X(a.start_s)), x2 = clampX(X(std::max(a.end_s, a.start_s)));
      const Points quad{{x1, clampY(Y(a.position_m))}, {x2, clampY(Y(a.end_position_m))},
                        {x2, clampY(Y(b.end_position_m))}, {x1, clampY(Y(b.position_m))}};
      const auto it = task_by_id.find(task);
      const double centre = it != task_by_id.end()
                                ? it->second->position_m
                                : 0.25 * (a.position_m + a.end_position_m + b.position_m + b.end_position_m);
      doc.polygon(quad, kMirrorColour, kMirrorColour, 0.2,
                  task + " (mirror): " + fmt("%.2f", a.start_s) + "–" + fmt("%.2f", a.end_s) + " s about " + fmt("%.3f", centre) + " m");
      doc.line(x1, clampY(Y(centre)), x2, clampY(Y(centre)), kMirrorColour, 1, "2,2");
      svg::Box box{x1, fr.y1, x2, fr.y0};
      for (const auto& [px, py] : quad) box.y0 = std::min(box.y0, py), box.y1 = std::max(box.y1, py);
      const int owner = static_cast<int>(bars.size() + mirrors.size());
      placer.add_box(box, owner);
      mirrors.push_back({task, box, owner});
    }
  }
  doc.end_group();

  // Trajectories: one path per CAFE and clamp state in effect.
  doc.begin_group("class=\"trajectories\"");
  for (std::size_t c = 0; c < n; ++c) {
    const CafeSchedule& cs = s.cafes[c];
    const int ci = sc.cafe_index(cs.id);
    const double x0 = ci >= 0 ? sc.cafes[ci].position_m : (cs.trajectory.empty() ? 0 : cs.trajectory.front().position_m);
    auto pos = [&](double u) { return position_at(cs.trajectory, x0, u); };
    std::vector<std::pair<double, ClampState>> changes{{0.0, ClampState::stationary}};
    for (const ClampCommand& k : cs.commands) changes.emplace_back(k.t_s + s.engage_delay_s, k.clamp);
    changes.emplace_back(tmax, ClampState::stationary);
    std::vector<Points> by_state[3];
    double t = 0;
    std::size_t knot = 0;
    for (std::size_t i = 0; i + 1 < changes.size(); ++i) {
      const double a = std::max(t, changes[i].first), b = std::min(tmax, changes[i + 1].first);
      if (b <= a) continue;
      Points pts;
      add_point(pts, X(a), clampY(Y(pos(a))));
      while (knot < cs.trajectory.size() && cs.trajectory[knot].t_s <= a) ++knot;
      for (; knot < cs.trajectory.size() && cs.trajectory[knot].t_s < b; ++knot) {
        add_point(pts, X(cs.trajectory[knot].t_s), clampY(Y(cs.trajectory[knot].position_m)));
      }
      add_point(pts, X(b), clampY(Y(pos(b))));
      t = b;
      if (pts.size() < 2) continue;  // shorter than a pixel: nothing to see
      for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
        placer.add_segment(pts[k].first, pts[k].second, pts[k + 1].first, pts[k + 1].second, 1.5);
      }
      by_state[static_cast<int>(changes[i].second)].push_back(std::move(pts));
    }
    doc.path(by_state[static_cast<int>(ClampState::stationary)], col[c], 1.0);
    doc.path(by_state[static_cast<int>(ClampState::upper)], col[c], 2.4);
    doc.path(by_state[static_cast<int>(ClampState::lower)], col[c], 2.4, "7,4");
    // Clamp switches where they take effect.
    if (!switch_marks[c]) continue;
    doc.begin_group("fill=\"white\" stroke=\"" + col[c] + "\"");
    double last_x = -1e9, last_y = -1e9;
    for (const ClampCommand& k : cs.commands) {
      const double te = k.t_s + s.engage_delay_s;
      if (te > tmax) continue;
      // (kept whole inside the frame: moved at most its radius off the exact instant)
      const double px = std::clamp(X(te), fr.x0 + 3, fr.x1 - 3), py = std::clamp(Y(pos(te)), fr.y0 + 3, fr.y1 - 3);
      if (std::abs(px - last_x) < 4 && std::abs(py - last_y) < 4) continue;
      doc.circle(px, py, 2.0, "");
      placer.add_box(svg::Box{px, py, px, py}.inflated(2.5));
      last_x = px, last_y = py;
    }
    doc.end_group();
  }
  doc.end_group();
  if (s.makespan_s > 0) {
    const double xm = X(s.makespan_s);
    doc.line(xm, fr.y0, xm, fr.y1, kMakespanColour, 1.2, "6,4");
    placer.add_segment(xm, fr.y0, xm, fr.y1, 1.0);
  }

  // Task labels: longest bars first; one label per task and phase (crew members share
  // it); in the bar when it has room above the CAFE's line, else just above or below it,
  // else dropped (the bar's tooltip still names it).
  std::vector<std::size_t> order(bars.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return bars[a].box.width() > bars[b].box.width(); });
  // Every task and phase wants one label; crews share it (it goes on each member's bar
  // where it fits inside, else once beside one of them).
  std::map<std::string, std::vector<std::size_t>> members;  // (task, phase) → its single bars
  std::vector<std::string> keys;                            // in label priority order
  std::size_t wanted = mirrors.size(), labels = 0;
  {
    std::map<std::string, bool> seen;
    for (const CafeSchedule& c : s.cafes) {
      for (const ScheduledTask& e : c.tasks) {
        if (!is_mirror(e.task)) seen[e.task + "\n" + e.phase] = true;
      }
    }
    wanted += seen.size();
    for (std::size_t i : order) {
      if (bars[i].count != 1) continue;
      const ScheduledTask& e = s.cafes[bars[i].cafe].tasks[bars[i].first];
      auto& m = members[e.task + "\n" + e.phase];
      if (m.empty()) keys.push_back(e.task + "\n" + e.phase);
      m.push_back(i);
    }
  }
  enum class Where { inside, beside };
  auto try_label = [&](const svg::Box& target, const std::string& text, const std::string& colour, int owner,
                       Where where, bool tinted) {
    const svg::Box chip = svg::label_box(0, 0, text, kLabelSize);
    const double w = chip.width(), h = chip.height(), cx = 0.5 * (target.x0 + target.x1);
    const double cy = 0.5 * (target.y0 + target.y1);
    std::vector<svg::Box> cands;
    auto add = [&](double x, double y) { cands.push_back(svg::label_box(x, y, text, kLabelSize)); };
    if (where == Where::inside) {
      // In the upper half of the bar, clear of the CAFE's own line through its middle.
      if (target.width() >= w + 2 && target.height() >= 2 * h + 2) add(cx, target.y0 + 1 + h / 2);
    } else {
      for (double y : {target.y0 - 1 - h / 2, target.y1 + 1 + h / 2}) {
        add(cx, y);
        add(target.x0 + w / 2, y);
        add(target.x1 - w / 2, y);
      }
      add(target.x0 - 2 - w / 2, cy);
      add(target.x1 + 2 + w / 2, cy);
    }
    const auto k = placer.place(cands, owner);
    if (!k) return false;
    const svg::Box& box = cands[*k];
    const svg::Rgb under = background_at(0.5 * (box.y0 + box.y1));
    const std::string chip_fill =
        svg::to_hex(where == Where::inside && tinted ? svg::mix(svg::parse_colour(colour), under, kBarOpacity) : under);
    doc.label(box, text, kLabelSize, svg::readable_on(colour, chip_fill), chip_fill);
    return true;
  };
  for (const std::string& key : keys) {
    const std::vector<std::size_t>& m = members[key];
    const ScheduledTask& e = s.cafes[bars[m.front()].cafe].tasks[bars[m.front()].first];
    const std::string text = e.task + (e.phase == "pick" ? " ↑" : e.phase == "place" ? " ↓" : "");
    bool done = false;
    for (std::size_t i : m) {
      done = try_label(bars[i].box, text, col[bars[i].cafe], static_cast<int>(i), Where::inside, true) || done;
    }
    for (std::size_t k = 0; k < m.size() && !done; ++k) {
      done = try_label(bars[m[k]].box, text, col[bars[m[k]].cafe], static_cast<int>(m[k]), Where::beside, true);
    }
    labels += done ? 1 : 0;
  }
  for (const Mirror& m : mirrors) {
    const std::string text = m.task + " ↕";
    const bool done = try_label(m.box, text, kMirrorColour, m.owner, Where::inside, false) ||
                      try_label(m.box, text, kMirrorColour, m.owner, Where::beside, false);
    labels += done ? 1 : 0;
  }
  doc.end_group();
  doc.end_group();
  doc.frame(fr);

  std::string sub = count_of(static_cast<long long>(n), "CAFE") + ", " +
                    count_of(static_cast<long long>(sc.tasks.size()), "task") + ", drive " +
                    fmt("%.0f", sc.rig.drive.speed_mps * 1000) + " mm/s";
  if (labels < wanted) {
    sub += "; " + std::to_string(labels) + " of " + std::to_string(wanted) + " task labels shown (hover a bar for any task)";
  }
  doc.text(0.5 * (fr.x0 + fr.x1), 42, sub, 11, "middle", "#555555");
  legend.draw(doc, fr.x1 + 16, fr.y0);
  return doc.str();
}

}  // namespace cafes
