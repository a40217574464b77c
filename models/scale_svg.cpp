#include "cafes/models/scale_svg.hpp"

#include <algorithm>
#include <cmath>

#include "cafes/core/format.hpp"
#include "cafes/core/svg.hpp"
#include "cafes/models/rig.hpp"
#include "cafes/models/scale.hpp"

namespace cafes {

std::string scale_svg(const Rig& rig, const ScaleStudy& st) {
  const ScaleStudyOptions& o = st.options;
  const double limit_mm = o.max_sag_m * 1000, cap_mm = 5 * limit_mm;
  const std::size_t panels = o.cafe_counts.size();
  const double pw = 720, ph = 420;
  const std::size_t cols = panels > 1 ? 2 : 1, rows = (panels + cols - 1) / cols;
  svg::Document doc(pw * static_cast<double>(cols), 60 + ph * static_cast<double>(rows + 1));
  doc.text(pw * static_cast<double>(cols) / 2, 30,
           "Scalability of " + fmt("%g", o.cafe_mass_kg) + " kg CAFEs on rig \"" + rig.name + "\" (" +
               count_of(rig.cables.count, "cable") + ", " + to_string(rig.sag_model) + " sag model)",
           18, "middle");
  // The same axes in every panel: pretension from 0, sag from 0 to the largest value
  // shown (at most the cap; steeper parts of the curves leave through the top).
  double top_mm = limit_mm, max_T = 0;
  for (const ScaleCurve& cur : st.curves) {
    for (double s : cur.max_sag_m) top_mm = std::max(top_mm, std::min(cap_mm, s * 1000));
  }
  for (double t : o.pretensions_N) max_T = std::max(max_T, t);
  const svg::Axis ya = svg::nice_axis(0, top_mm, 6), xa = svg::nice_axis(0, max_T, 6);
  doc.text(pw * static_cast<double>(cols) / 2, 50,
           "largest sag against the pretension per cable, evenly spaced CAFEs; curves leave the panels above " +
               ya.label(ya.hi) + " mm",
           12, "middle", "#555555");
  for (std::size_t k = 0; k < panels; ++k) {
    svg::Chart c;
    const int n = o.cafe_counts[k];
    c.title = count_of(n, "CAFE") + " per span";
    c.x_label = "pretension per cable (N)";
    c.y_label = "largest sag (mm)";
    c.x_range = std::pair(xa.lo, xa.hi);
    c.y_range = std::pair(ya.lo, ya.hi);
    c.y_refs.push_back({limit_mm, "limit " + fmt("%g", limit_mm) + " mm"});
    std::size_t idx = 0;
    for (const ScaleCurve& cur : st.curves) {
      if (cur.cafes != n) continue;
      svg::Series s;
      s.label = "span " + fmt("%g", cur.span_m) + " m";
      s.colour = svg::colour(idx++);
      for (std::size_t i = 0; i < o.pretensions_N.size(); ++i) s.points.emplace_back(o.pretensions_N[i], cur.max_sag_m[i] * 1000);
      s.markers = s.points.size() < 40;
      c.series.push_back(std::move(s));
    }
    c.draw(doc, pw * static_cast<double>(k % cols), 60 + ph * static_cast<double>(k / cols), pw, ph);
  }
  // Bottom panel: the pretension needed for the limit vs span, one line per CAFE count.
  svg::Chart need;
  need.title = "pretension needed for a largest sag of " + fmt("%g", limit_mm) + " mm";
  need.x_label = "span (m)";
  need.y_label = "pretension per cable (N)";
  need.y_from_zero = true;
  double max_span = 0;
  for (double s : o.spans_m) max_span = std::max(max_span, s);
  need.x_range = std::pair(0.0, svg::nice_axis(0, max_span, 6).hi);
  if (rig.cables.breaking_load_N) {
    need.y_refs.push_back({*rig.cables.breaking_load_N, "breaking load " + fmt("%g", *rig.cables.breaking_load_N) + " N"});
  }
  for (std::size_t k = 0; k < panels; ++k) {
    svg::Series s;
    const int n = o.cafe_counts[k];
    s.label = count_of(n, "CAFE");
    s.colour = svg::colour(k);
    s.markers = true;
    for (const ScaleCurve& cur : st.curves) {
      if (cur.cafes == n && cur.required_pretension_N) s.points.emplace_back(cur.span_m, *cur.required_pretension_N);
    }
    need.series.push_back(std::move(s));
  }
  need.draw(doc, 0, 60 + ph * static_cast<double>(rows), pw * static_cast<double>(cols), ph);
  return doc.str();
}

}  // namespace cafes
