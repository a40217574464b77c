#include "cafes/models/simulation_svg.hpp"

#include <algorithm>

#include "cafes/core/svg.hpp"
#include "cafes/models/dynamics.hpp"

namespace cafes {

namespace {

const char* event_symbol(ClampState s) {
  return s == ClampState::upper ? "+" : s == ClampState::lower ? "−" : "0";
}

}  // namespace

std::string simulation_svg(const std::string& name, const DynamicsModel& model, const SimulationResult& r) {
  const std::size_t n = model.cafes.size(), ns = r.t_s.size();
  svg::Chart chart;
  chart.title = "Vertical displacement of each CAFE (" + name + ")";
  chart.x_label = "time (s)";
  chart.y_label = "z (mm, up; sag = −z)";
  chart.width = 960;
  // One event lane per CAFE above the plot; narrower lanes (ticks only) for long lines.
  const bool glyphs = n <= 16;
  const double lane = glyphs ? 13 : std::max(3.0, 160.0 / static_cast<double>(n));
  chart.top_extra = lane * static_cast<double>(n) + 8;
  chart.height = 440 + chart.top_extra;
  chart.x_range = std::pair(0.0, r.duration_s > 0 ? r.duration_s : 1.0);
  const std::size_t buckets = 1500;
  const std::size_t per = std::max<std::size_t>(1, ns / buckets);
  for (std::size_t i = 0; i < n; ++i) {
    svg::Series s;
    s.label = model.cafes[i].id;
    for (std::size_t b = 0; b < ns; b += per) {
      const std::size_t e = std::min(ns, b + per);
      std::size_t lo = b, hi = b;
      for (std::size_t k = b; k < e; ++k) {
        if (r.z_m[k * n + i] < r.z_m[lo * n + i]) lo = k;
        if (r.z_m[k * n + i] > r.z_m[hi * n + i]) hi = k;
      }
      const std::size_t first = std::min(lo, hi), second = std::max(lo, hi);
      s.points.emplace_back(r.t_s[first], r.z_m[first * n + i] * 1000);
      if (second != first) s.points.emplace_back(r.t_s[second], r.z_m[second * n + i] * 1000);
    }
    chart.series.push_back(std::move(s));
  }
  for (const ClampEvent& e : r.events) {
    if (e.t_s <= r.duration_s && e.cafe >= 0 && static_cast<std::size_t>(e.cafe) < n) {
      chart.x_marks.emplace_back(
          e.t_s, svg::to_hex(svg::mix(svg::parse_colour(svg::colour(static_cast<std::size_t>(e.cafe))), {1, 1, 1}, 0.5)));
    }
  }
  chart.extra_legend.heading("clamp events (lanes above)");
  chart.extra_legend.glyph("clamp on the upper strand (+v)", "+", "#222222");
  chart.extra_legend.glyph("clamp on the lower strand (−v)", "−", "#222222");
  chart.extra_legend.glyph("clamp on the stationary cable", "0", "#222222");
  chart.extra_legend.note(glyphs ? "tick: effect time; symbol where room" : "tick: effect time");

  svg::Document doc(chart.width, chart.height);
  const svg::Frame f = chart.draw(doc, 0, 0, chart.width, chart.height);
  const double lanes_top = f.box.y0 - chart.top_extra + 4;
  const svg::Box lanes{f.box.x0, lanes_top, f.box.x1, f.box.y0 - 2};
  svg::LabelPlacer placer({lanes.x0 - 8, lanes.y0 - 1, lanes.x1 + 8, lanes.y1 + 1});
  doc.begin_group("class=\"event-lanes\"");
  for (std::size_t i = 0; i < n; ++i) {
    const double y0 = lanes_top + lane * static_cast<double>(i), y1 = y0 + lane;
    const std::string c = i < chart.series.size() && !chart.series[i].colour.empty() ? chart.series[i].colour : svg::colour(i);
    const std::string ink = svg::readable_on(c, "#ffffff");
    if (glyphs) {
      doc.text(f.box.x0 - 6, y1 - 3, model.cafes[i].id, 10, "end", ink);
      placer.add_box(svg::text_box(f.box.x0 - 6, y1 - 3, model.cafes[i].id, 10, "end"));
    }
    doc.line(f.box.x0, y1, f.box.x1, y1, "#eeeeee");
  }
  for (const ClampEvent& e : r.events) {
    if (e.t_s > r.duration_s || e.cafe < 0 || static_cast<std::size_t>(e.cafe) >= n) continue;
    const std::size_t i = static_cast<std::size_t>(e.cafe);
    const std::string c = svg::colour(i), ink = svg::readable_on(c, "#ffffff");
    const double x = f.X(e.t_s), y1 = lanes_top + lane * static_cast<double>(i + 1);
    doc.line(x, y1 - std::min(4.0, lane - 1), x, y1, ink, 1.2);
    if (!glyphs) continue;
    const std::string sym = event_symbol(e.clamp);
    const svg::Box box = svg::label_box(x, y1 - 4 - 0.5 * (lane - 4), sym, 10, 0.5);
    if (placer.place({box})) doc.label(box, sym, 10, ink, "#ffffff");
  }
  doc.end_group();
  return doc.str();
}

}  // namespace cafes
