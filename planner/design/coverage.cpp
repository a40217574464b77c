// Plan-view geometry on CGAL: Boolean set operations on polygons with exact
// constructions (Epeck), so differences and unions of beds, obstacles and reach regions
// never fail on degenerate (touching, collinear) input.
#include "cafes/planner/design/coverage.hpp"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>

#include "cafes/core/error.hpp"

namespace cafes {

namespace {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using Point = K::Point_2;
using Polygon = CGAL::Polygon_2<K>;
using PolygonWithHoles = CGAL::Polygon_with_holes_2<K>;
using PolygonSet = CGAL::Polygon_set_2<K>;

Polygon to_cgal(const std::vector<PlanPoint>& vertices) {
  Polygon p;
  for (const auto& [x, y] : vertices) p.push_back(Point(x, y));
  if (p.is_clockwise_oriented()) p.reverse_orientation();
  return p;
}

std::vector<PlanPoint> from_cgal(const Polygon& p) {
  std::vector<PlanPoint> out;
  out.reserve(p.size());
  for (auto it = p.vertices_begin(); it != p.vertices_end(); ++it) {
    out.emplace_back(CGAL::to_double(it->x()), CGAL::to_double(it->y()));
  }
  return out;
}

std::vector<PolygonWithHoles> pieces(const PolygonSet& set) {
  std::vector<PolygonWithHoles> out;
  set.polygons_with_holes(std::back_inserter(out));
  return out;
}

double area_of(const PolygonSet& set) {
  K::FT total = 0;
  for (const PolygonWithHoles& pwh : pieces(set)) {
    total += pwh.outer_boundary().area();
    for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) total += h->area();  // holes are clockwise: negative
  }
  return CGAL::to_double(total);
}

std::vector<PlanRegion> regions_of(const PolygonSet& set) {
  std::vector<PlanRegion> out;
  for (const PolygonWithHoles& pwh : pieces(set)) {
    PlanRegion r;
    r.push_back(from_cgal(pwh.outer_boundary()));
    for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) r.push_back(from_cgal(*h));
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

double signed_area_m2(const std::vector<PlanPoint>& v) {
  double a = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto& p = v[i];
    const auto& q = v[(i + 1) % v.size()];
    a += p.first * q.second - q.first * p.second;
  }
  return a / 2;
}

bool is_simple_polygon(const std::vector<PlanPoint>& vertices) {
  using Ki = CGAL::Exact_predicates_inexact_constructions_kernel;
  CGAL::Polygon_2<Ki> p;
  for (const auto& [x, y] : vertices) p.push_back(Ki::Point_2(x, y));
  return p.is_simple();
}

struct BedGeometry::Impl {
  PolygonSet beds;  // beds minus obstacles
  std::vector<Polygon> each_bed, obstacles;
  double length_m = 0;
};

BedGeometry::BedGeometry(const Greenhouse& house) : impl_(std::make_unique<Impl>()) {
  impl_->length_m = house.length_m;
  for (const PlanPolygon& bed : house.beds) {
    impl_->each_bed.push_back(to_cgal(bed.vertices_m));
    impl_->beds.join(impl_->each_bed.back());
  }
  for (const PlanPolygon& obstacle : house.obstacles) {
    impl_->obstacles.push_back(to_cgal(obstacle.vertices_m));
    impl_->beds.difference(impl_->obstacles.back());
  }
}

std::vector<double> BedGeometry::bed_areas_in_band_m2(double y_from_m, double y_to_m) const {
  // The house lies in [0, length] x [0, y_max of the beds]: clip the band to just beyond it.
  double y_max = 0;
  for (const Polygon& b : impl_->each_bed) y_max = std::max(y_max, b.bbox().ymax());
  const double lo = std::max(y_from_m, -1.0), hi = std::min(y_to_m, y_max + 1), L = impl_->length_m;
  std::vector<double> out(impl_->each_bed.size(), 0.0);
  if (!(hi > lo)) return out;
  const Polygon band = to_cgal({{-1, lo}, {L + 1, lo}, {L + 1, hi}, {-1, hi}});
  for (std::size_t i = 0; i < out.size(); ++i) {
    PolygonSet s(impl_->each_bed[i]);
    s.intersection(band);
    if (s.is_empty()) continue;
    for (const Polygon& o : impl_->obstacles) s.difference(o);
    out[i] = area_of(s);
  }
  return out;
}

BedGeometry::~BedGeometry() = default;

double BedGeometry::area_m2() const { return area_of(impl_->beds); }

std::vector<PlanRegion> BedGeometry::regions() const { return regions_of(impl_->beds); }

std::vector<std::pair<double, double>> BedGeometry::y_extents() const {
  std::vector<std::pair<double, double>> out;
  for (const PolygonWithHoles& pwh : pieces(impl_->beds)) {
    const auto box = pwh.outer_boundary().bbox();
    out.emplace_back(box.ymin(), box.ymax());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<PlanPoint> reach_polygon(double y_m, double reach_m, double x_from_m, double x_to_m) {
  CAFES_REQUIRE(reach_m > 0 && x_from_m <= x_to_m, "reach " << reach_m << ", travel " << x_from_m << ".." << x_to_m);
  // Right cap from -90° to +90° around (x_to, y), left cap from +90° to 270° around
  // (x_from, y): the convex hull of the two copies of the inscribed regular polygon,
  // i.e. the Minkowski sum of the travel segment and that polygon. kCapVertices is a
  // multiple of 4 so the ±90° points (the band edges y ± reach) are exact vertices.
  static_assert(kCapVertices % 4 == 0);
  std::vector<PlanPoint> out;
  const int quarter = kCapVertices / 4;
  const double step = 2 * std::numbers::pi / kCapVertices;
  for (int k = -quarter; k <= quarter; ++k) {
    const double a = k * step;
    const double c = (k == -quarter || k == quarter) ? 0.0 : std::cos(a);
    const double s = k == -quarter ? -1.0 : (k == quarter ? 1.0 : std::sin(a));
    out.emplace_back(x_to_m + reach_m * c, y_m + reach_m * s);
  }
  for (int k = quarter; k <= 3 * quarter; ++k) {
    if (x_from_m == x_to_m && (k == quarter || k == 3 * quarter)) continue;  // shared with the right cap
    const double a = k * step;
    const double c = (k == quarter || k == 3 * quarter) ? 0.0 : std::cos(a);
    const double s = k == quarter ? 1.0 : (k == 3 * quarter ? -1.0 : std::sin(a));
    out.emplace_back(x_from_m + reach_m * c, y_m + reach_m * s);
  }
  return out;
}

CoverageResult BedGeometry::coverage(const std::vector<double>& lines_y_m, double reach_m, double x_from_m,
                                     double x_to_m) const {
  CoverageResult r;
  r.bed_area_m2 = area_m2();
  PolygonSet covered;
  for (double y : lines_y_m) covered.join(to_cgal(reach_polygon(y, reach_m, x_from_m, x_to_m)));
  covered.intersection(impl_->beds);
  r.covered_area_m2 = area_of(covered);
  r.fraction = r.bed_area_m2 > 0 ? r.covered_area_m2 / r.bed_area_m2 : 1.0;
  r.covered_regions = regions_of(covered);

  // Nearest-line split: line i takes the covered area between the midpoints to its
  // neighbours (the reach regions share their x extent, so nearest in y is nearest).
  std::vector<std::size_t> order(lines_y_m.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return lines_y_m[a] < lines_y_m[b]; });
  r.assigned_m2.assign(lines_y_m.size(), 0.0);
  r.assigned_regions.assign(lines_y_m.size(), {});
  const double x_lo = x_from_m - reach_m - 1, x_hi = x_to_m + reach_m + 1;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double y = lines_y_m[order[k]];
    const double lo = k == 0 ? y - reach_m - 1 : (lines_y_m[order[k - 1]] + y) / 2;
    const double hi = k + 1 == order.size() ? y + reach_m + 1 : (lines_y_m[order[k + 1]] + y) / 2;
    if (!(hi > lo)) continue;  // coincident lines: the first takes the area
    PolygonSet strip(to_cgal({{x_lo, lo}, {x_hi, lo}, {x_hi, hi}, {x_lo, hi}}));
    strip.intersection(covered);
    r.assigned_m2[order[k]] = area_of(strip);
    r.assigned_regions[order[k]] = regions_of(strip);
  }
  return r;
}

namespace {

// Constrained Delaunay triangulation of polygons with holes (the CGAL manual's
// "triangulating a polygonal domain"): faces are marked by their nesting level, counted
// in crossings of constrained edges from the infinite face; odd levels are inside.
struct FaceInfo {
  int nesting_level = -1;
};
using Ki = CGAL::Exact_predicates_inexact_constructions_kernel;
using CdtFaceBase = CGAL::Constrained_triangulation_face_base_2<Ki, CGAL::Triangulation_face_base_with_info_2<FaceInfo, Ki>>;
using CdtTds = CGAL::Triangulation_data_structure_2<CGAL::Triangulation_vertex_base_2<Ki>, CdtFaceBase>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Ki, CdtTds, CGAL::Exact_predicates_tag>;

void mark_domains(Cdt& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().nesting_level = -1;
  std::vector<Cdt::Edge> border;
  auto flood = [&](Cdt::Face_handle start, int level) {
    if (start->info().nesting_level != -1) return;
    std::vector<Cdt::Face_handle> queue = {start};
    while (!queue.empty()) {
      const Cdt::Face_handle f = queue.back();
      queue.pop_back();
      if (f->info().nesting_level != -1) continue;
      f->info().nesting_level = level;
      for (int i = 0; i < 3; ++i) {
        const Cdt::Face_handle n = f->neighbor(i);
        if (n->info().nesting_level != -1) continue;
        if (cdt.is_constrained(Cdt::Edge(f, i))) {
          border.emplace_back(f, i);
        } else {
          queue.push_back(n);
        }
      }
    }
  };
  flood(cdt.infinite_face(), 0);
  while (!border.empty()) {
    const Cdt::Edge e = border.back();
    border.pop_back();
    const Cdt::Face_handle n = e.first->neighbor(e.second);
    if (n->info().nesting_level == -1) flood(n, e.first->info().nesting_level + 1);
  }
}

}  // namespace

std::vector<PlanTriangle> triangulate(const std::vector<PlanRegion>& regions) {
  Cdt cdt;
  for (const PlanRegion& region : regions) {
    for (const std::vector<PlanPoint>& ring : region) {
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const PlanPoint& a = ring[i];
        const PlanPoint& b = ring[(i + 1) % ring.size()];
        if (a != b) cdt.insert_constraint(Ki::Point_2(a.first, a.second), Ki::Point_2(b.first, b.second));
      }
    }
  }
  mark_domains(cdt);
  std::vector<PlanTriangle> out;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info().nesting_level % 2 != 1) continue;
    PlanTriangle t;
    for (int i = 0; i < 3; ++i) t[i] = {f->vertex(i)->point().x(), f->vertex(i)->point().y()};
    out.push_back(t);
  }
  return out;
}

std::optional<std::pair<double, double>> unreachable_band(double lo_m, double hi_m, double reach_m) {
  if (!(hi_m - lo_m > 2 * reach_m)) return std::nullopt;
  return std::pair(lo_m + reach_m, hi_m - reach_m);
}

std::vector<double> place_lines(std::vector<std::pair<double, double>> extents, double reach_m,
                                std::vector<std::pair<double, double>> closed, std::size_t max_lines) {
  CAFES_REQUIRE(reach_m > 0, "reach_m = " << reach_m);
  constexpr double kTol = 1e-9;  // m: a bed edge this close to a band edge counts as covered
  std::sort(extents.begin(), extents.end());
  // The open intervals no line may lie in, merged (their ends are allowed).
  std::sort(closed.begin(), closed.end());
  std::vector<std::pair<double, double>> bans;
  for (const auto& b : closed) {
    if (!(b.second > b.first)) continue;
    if (!bans.empty() && b.first < bans.back().second) {
      bans.back().second = std::max(bans.back().second, b.second);
    } else {
      bans.push_back(b);
    }
  }
  auto ban_at = [&](double y) -> const std::pair<double, double>* {
    for (const auto& b : bans) {
      if (b.first < y && y < b.second) return &b;
    }
    return nullptr;
  };
  // The lowest bed point at or above t (after `above`: strictly above t), if any.
  auto lowest_from = [&](double t, bool above) -> std::optional<double> {
    std::optional<double> best;
    for (const auto& [lo, hi] : extents) {
      if (above ? hi > t + kTol : hi >= t - kTol) {
        const double start = std::max(lo, t);
        if (!best || start < *best) best = start;
      }
    }
    return best;
  };
  std::vector<double> lines;
  if (extents.empty()) return lines;
  std::optional<double> u = extents.front().first;  // lowest point not yet covered
  double covered_to = -INFINITY;                      // the last line's band top
  while (u) {
    // The highest allowed position within reach of u.
    const auto* b = ban_at(*u + reach_m);
    const double y = b ? b->first : *u + reach_m;
    // Within a ban, no line may stand within reach of u, or (u being where the last band
    // ends, the points just above it uncovered) none reaches past that band: skip to the
    // first point a line at the ban's upper end reaches.
    if (b && (y < *u - reach_m - kTol || y + reach_m <= covered_to + kTol)) {
      if (!std::isfinite(b->second)) break;
      u = lowest_from(b->second - reach_m, false);
      continue;
    }
    const double top = y + reach_m;
    double h = *u;  // highest bed point this line is responsible for
    for (const auto& [lo, hi] : extents) {
      if (lo <= top + kTol && hi >= *u) h = std::max(h, std::min(hi, top));
    }
    // The allowed position nearest the middle of [u, h] that still reaches both ends.
    double line = (*u + h) / 2;
    if (const auto* c = ban_at(line)) {
      const bool low_ok = c->first >= h - reach_m - kTol, high_ok = c->second <= *u + reach_m + kTol;
      line = low_ok && (!high_ok || line - c->first <= c->second - line) ? c->first : high_ok ? c->second : y;
    }
    lines.push_back(line);
    if (lines.size() > max_lines) break;
    covered_to = top;
    u = lowest_from(top, true);
  }
  return lines;
}

}  // namespace cafes
