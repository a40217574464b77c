#include "cafes/models/simulation_svg.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "cafes/core/svg.hpp"
#include "cafes/models/dynamics.hpp"

namespace cafes {

namespace {

using Points = std::vector<std::pair<double, double>>;

constexpr std::size_t kOverlayMax = 4;  // more CAFEs: one strip each
constexpr double kGlyphSize = 10;
constexpr double kTick = 4;                    // px
constexpr double kLane = kGlyphSize + 1 + kTick + 1.5;  // a symbol over a tick

const char* event_symbol(ClampState s) { return s == ClampState::upper ? "+" : s == ClampState::lower ? "−" : "0"; }

/// z (mm) of CAFE i against time, min/max-decimated to about `buckets` columns so long
/// runs keep their envelope.
Points decimated(const SimulationResult& r, std::size_t n, std::size_t i, std::size_t buckets) {
  const std::size_t ns = r.t_s.size(), per = std::max<std::size_t>(1, ns / buckets);
  Points p;
  for (std::size_t b = 0; b < ns; b += per) {
    const std::size_t e = std::min(ns, b + per);
    std::size_t lo = b, hi = b;
    for (std::size_t k = b; k < e; ++k) {
      if (r.z_m[k * n + i] < r.z_m[lo * n + i]) lo = k;
      if (r.z_m[k * n + i] > r.z_m[hi * n + i]) hi = k;
    }
    const std::size_t first = std::min(lo, hi), second = std::max(lo, hi);
    p.emplace_back(r.t_s[first], r.z_m[first * n + i] * 1000);
    if (second != first) p.emplace_back(r.t_s[second], r.z_m[second * n + i] * 1000);
  }
  return p;
}

bool drawn(const ClampEvent& e, const SimulationResult& r, std::size_t n) {
  return e.t_s <= r.duration_s && e.cafe >= 0 && static_cast<std::size_t>(e.cafe) < n;
}

void event_legend(svg::Legend& legend, bool glyphs) {
  legend.heading("clamp events");
  legend.glyph("clamp on the upper strand (+v)", "+", "#222222");
  legend.glyph("clamp on the lower strand (−v)", "−", "#222222");
  legend.glyph("clamp on the stationary cable", "0", "#222222");
  legend.note(glyphs ? "tick: effect time; symbol where room" : "tick: effect time");
}

/// One clamp-event lane: a tick at every event of CAFE i and its symbol where it clears
/// the symbols already placed. The lane is the band [y0, y1] above a plot.
void draw_lane(svg::Document& doc, svg::LabelPlacer& placer, const SimulationResult& r, std::size_t n, std::size_t i,
               double y1, double lane, bool glyphs, const std::function<double(double)>& X) {
  const std::string ink = svg::readable_on(svg::colour(i), "#ffffff");
  for (const ClampEvent& e : r.events) {
    if (!drawn(e, r, n) || static_cast<std::size_t>(e.cafe) != i) continue;
    const double x = X(e.t_s);
    doc.line(x, y1 - std::min(kTick, lane - 1), x, y1, ink, 1.2);
    if (!glyphs) continue;
    const std::string sym = event_symbol(e.clamp);
    // the symbol just above its tick
    const svg::Box box = svg::label_box(x, y1 - kTick - 0.5 - 0.5 * (kGlyphSize + 1), sym, kGlyphSize, 0.5);
    if (placer.place({box})) doc.label(box, sym, kGlyphSize, ink, "#ffffff");
  }
}

/// Up to kOverlayMax CAFEs: one plot, the event lanes above it.
std::string overlay(const std::string& name, const DynamicsModel& model, const SimulationResult& r) {
  const std::size_t n = model.cafes.size();
  svg::Chart chart;
  chart.title = "Vertical displacement of each CAFE (" + name + ")";
  chart.x_label = "time (s)";
  chart.y_label = "z (mm, up; sag = −z)";
  chart.width = 960;
  const double lane = kLane;
  chart.top_extra = lane * static_cast<double>(n) + 8;
  chart.height = 440 + chart.top_extra;
  chart.x_range = std::pair(0.0, r.duration_s > 0 ? r.duration_s : 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    svg::Series s;
    s.label = model.cafes[i].id;
    s.colour = svg::colour(i);
    s.points = decimated(r, n, i, 1500);
    chart.series.push_back(std::move(s));
  }
  for (const ClampEvent& e : r.events) {
    if (!drawn(e, r, n)) continue;
    const svg::Rgb c = svg::parse_colour(svg::colour(static_cast<std::size_t>(e.cafe)));
    chart.x_marks.emplace_back(e.t_s, svg::to_hex(svg::mix(c, {1, 1, 1}, 0.5)));
  }
  event_legend(chart.extra_legend, true);

  svg::Document doc(chart.width, chart.height);
  const svg::Frame f = chart.draw(doc, 0, 0, chart.width, chart.height);
  const double lanes_top = f.box.y0 - chart.top_extra + 4;
  svg::LabelPlacer placer({f.box.x0 - 8, lanes_top - 1, f.box.x1 + 8, f.box.y0 - 1});
  doc.begin_group("class=\"event-lanes\"");
  for (std::size_t i = 0; i < n; ++i) {
    const double y1 = lanes_top + lane * static_cast<double>(i + 1);
    const std::string ink = svg::readable_on(svg::colour(i), "#ffffff");
    doc.text(f.box.x0 - 6, y1 - 3, model.cafes[i].id, 10, "end", ink);
    placer.add_box(svg::text_box(f.box.x0 - 6, y1 - 3, model.cafes[i].id, 10, "end"));
    doc.line(f.box.x0, y1, f.box.x1, y1, "#eeeeee");
  }
  for (std::size_t i = 0; i < n; ++i) {
    draw_lane(doc, placer, r, n, i, lanes_top + lane * static_cast<double>(i + 1), lane, true,
              [&](double t) { return f.X(t); });
  }
  doc.end_group();
  return doc.str();
}

/// More CAFEs: one strip per CAFE on a shared time axis, each with its own z scale and
/// its clamp-event lane just above it.
std::string strips(const std::string& name, const DynamicsModel& model, const SimulationResult& r) {
  const std::size_t n = model.cafes.size();
  const bool glyphs = n <= 24;
  const double strip = std::clamp(640.0 / static_cast<double>(n), 36.0, 80.0), lane = glyphs ? kLane : 6;
  svg::Legend legend;
  event_legend(legend, glyphs);
  const double W = 960, left = 76, right = legend.width() + 40, top = 44, bottom = 50;
  const double H = top + static_cast<double>(n) * (lane + strip) + bottom;
  svg::Document doc(W, H);
  const double x0 = left, x1 = W - right;
  const svg::Axis xa = svg::nice_axis(0, r.duration_s > 0 ? r.duration_s : 1.0, 8, 0, false);
  auto X = [&](double t) { return x0 + (t - xa.lo) / (xa.hi - xa.lo) * (x1 - x0); };
  doc.text(0.5 * (x0 + x1), 24, "Vertical displacement of each CAFE (" + name + ")", 15, "middle");
  doc.text(0.5 * (x0 + x1), 38, "z in mm (up; sag = −z), each CAFE on its own scale", 11, "middle", "#555555");
  svg::LabelPlacer placer({x0 - 8, top - 1, x1 + 8, H - bottom});
  doc.begin_group("class=\"event-lanes\"");
  for (std::size_t i = 0; i < n; ++i) {
    const double lane_bottom = top + static_cast<double>(i) * (lane + strip) + lane;
    draw_lane(doc, placer, r, n, i, lane_bottom, lane, glyphs, X);
  }
  doc.end_group();
  for (std::size_t i = 0; i < n; ++i) {
    const double y0 = top + static_cast<double>(i) * (lane + strip) + lane, y1 = y0 + strip;
    const svg::Box fr{x0, y0, x1, y1};
    const std::string colour = svg::colour(i);
    const Points data = decimated(r, n, i, 1500);
    double lo = 0, hi = 0;
    if (!data.empty()) {
      lo = hi = data.front().second;
      for (const auto& [t, z] : data) lo = std::min(lo, z), hi = std::max(hi, z);
    }
    const double pad = 0.08 * std::max(hi - lo, 1e-6);
    const svg::Axis ya = svg::nice_axis(lo - pad, hi + pad, 3);
    auto Y = [&](double z) { return y1 - (z - ya.lo) / (ya.hi - ya.lo) * strip; };
    for (double t : xa.ticks) doc.line(X(t), y0, X(t), y1, "#eeeeee");
    for (double z : {ya.lo, ya.hi}) doc.text(x0 - 6, Y(z) + (z == ya.hi ? 9 : -1), ya.label(z), 10, "end");
    doc.text(x0 - 40, 0.5 * (y0 + y1) + 4, model.cafes[i].id, 11, "end", svg::readable_on(colour, "#ffffff"));
    doc.begin_clip(fr);
    std::vector<double> marks;  // faint lines at the CAFE's own events, while sparse
    for (const ClampEvent& e : r.events) {
      if (drawn(e, r, n) && static_cast<std::size_t>(e.cafe) == i) marks.push_back(e.t_s);
    }
    if (marks.size() <= 200) {
      const std::string faint = svg::to_hex(svg::mix(svg::parse_colour(colour), {1, 1, 1}, 0.5));
      for (double t : marks) doc.line(X(t), y0, X(t), y1, faint, 0.7, "2,3");
    }
    Points px;
    for (const auto& [t, z] : data) px.emplace_back(X(t), Y(z));
    doc.path(svg::clip_polyline(px, fr), colour, 1.4);
    doc.end_group();
    doc.frame(fr);
  }
  const double yb = H - bottom;
  for (double t : xa.ticks) doc.text(X(t), yb + 16, xa.label(t), 11, "middle");
  doc.text(0.5 * (x0 + x1), H - 12, "time (s)", 12, "middle");
  legend.draw(doc, x1 + 16, top + lane);
  return doc.str();
}

}  // namespace

std::string simulation_svg(const std::string& name, const DynamicsModel& model, const SimulationResult& r) {
  return model.cafes.size() <= kOverlayMax ? overlay(name, model, r) : strips(name, model, r);
}

}  // namespace cafes
