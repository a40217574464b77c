#pragma once
/// Plan-view geometry of a greenhouse for `cafes design`: bed area (beds minus
/// obstacles), the area a cable line covers, and where to put the lines.
///
/// Frame: plan view, x along the lines, y across, metres. The geometry runs on CGAL
/// (exact constructions, Boolean set operations on polygons); CGAL stays inside
/// coverage.cpp.
///
/// Reach region of a line at y: every point within `reach_m` of the segment the CAFE
/// centres travel, [x_from, x_to] × {y}. That is the Minkowski sum of the segment and
/// the reach disc (a stadium). It is approximated by the Minkowski sum of the segment
/// and a regular polygon *inscribed* in the disc (kCapVertices vertices), so a point
/// counted as covered is always truly within reach; the area lost in the two end caps
/// is below 0.2 % of the caps' area (and zero along the straight part).
#include <array>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "cafes/planner/design/greenhouse.hpp"

namespace cafes {

using PlanPoint = std::pair<double, double>;  ///< (x, y), m
/// A polygon with holes: [0] is the outer boundary (counter-clockwise), the rest are
/// holes (clockwise).
using PlanRegion = std::vector<std::vector<PlanPoint>>;

/// Vertices of the inscribed polygon approximating the reach disc.
inline constexpr int kCapVertices = 64;

/// Shoelace signed area of a closed polygon (counter-clockwise > 0), m².
double signed_area_m2(const std::vector<PlanPoint>& vertices);
/// True when the polygon's boundary does not cross or touch itself.
bool is_simple_polygon(const std::vector<PlanPoint>& vertices);

struct CoverageResult {
  double bed_area_m2 = 0;               ///< area of the beds minus obstacles, m²
  double covered_area_m2 = 0;           ///< of which within reach of some line, m²
  double fraction = 0;                  ///< covered / bed (1 when there is no bed area)
  /// Per line (order of the lines given): covered bed area closer to this line than
  /// to any other (the area whose tasks the line's CAFEs do), m². Sums to covered.
  std::vector<double> assigned_m2;
  /// Per line: that covered bed area as regions (where the line's tasks come from).
  std::vector<std::vector<PlanRegion>> assigned_regions;
  std::vector<PlanRegion> covered_regions;   ///< union over lines ∩ beds, for drawing
};

/// Beds minus obstacles, computed once; coverage of any set of lines.
class BedGeometry {
 public:
  explicit BedGeometry(const Greenhouse& house);
  ~BedGeometry();
  BedGeometry(const BedGeometry&) = delete;
  BedGeometry& operator=(const BedGeometry&) = delete;

  /// Area of the beds minus obstacles, m².
  double area_m2() const;
  /// The bed pieces (beds minus obstacles), for drawing.
  std::vector<PlanRegion> regions() const;
  /// Per bed (Greenhouse::beds order): its area minus the obstacles between y_from_m and
  /// y_to_m (infinite bounds allowed), m².
  std::vector<double> bed_areas_in_band_m2(double y_from_m, double y_to_m) const;
  /// y extent [y_min, y_max] of each connected bed piece, sorted by y_min, m.
  std::vector<std::pair<double, double>> y_extents() const;
  /// Coverage of lines at `lines_y_m` whose CAFE centres travel [x_from_m, x_to_m].
  CoverageResult coverage(const std::vector<double>& lines_y_m, double reach_m, double x_from_m,
                          double x_to_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A triangle of the plan view, vertices (x, y) in m.
using PlanTriangle = std::array<PlanPoint, 3>;

/// The regions cut into triangles (constrained Delaunay triangulation, holes left out):
/// their union is the regions' area, for sampling points uniformly over it.
std::vector<PlanTriangle> triangulate(const std::vector<PlanRegion>& regions);

/// The reach region of one line (the approximated offset polygon), counter-clockwise.
std::vector<PlanPoint> reach_polygon(double y_m, double reach_m, double x_from_m, double x_to_m);

/// Fewest lines whose reach bands |y − y_line| ≤ reach cover every y in the union of
/// `extents` (closed intervals) that a line may reach, no line lying inside one of the
/// open intervals `closed_to_lines` (the house's outside, `line` obstacles). Exact:
/// greedy interval covering (sort by start; the lowest uncovered point u gets a line at
/// the highest allowed position within reach of it, at most u + reach; skip what it
/// covers) is optimal for covering a union of intervals with equal-length bands whose
/// centres are restricted to a closed set; a point with no allowed position within reach
/// is skipped (it stays uncovered: lost_to_bans). Each line is then moved to the allowed
/// position nearest the centre of the span of points it is responsible for, which keeps
/// the count and maximises the margin. Returns the line positions, increasing, m; stops
/// after max_lines + 1 lines (the caller refuses more than max_lines).
std::vector<double> place_lines(std::vector<std::pair<double, double>> extents, double reach_m,
                                std::vector<std::pair<double, double>> closed_to_lines = {},
                                std::size_t max_lines = 1000000);

/// The y no line reaches when no line may lie in the open interval (lo, hi): (lo + reach,
/// hi − reach), or nullopt when that is empty.
std::optional<std::pair<double, double>> unreachable_band(double lo_m, double hi_m, double reach_m);

}  // namespace cafes
