#pragma once
/// Step 1 of the design pipeline (internal): the constants of one house that every
/// line shares, the support layouts a line can have at the posts, and the CAFE
/// placements the sag and tension checks use (with their taut-string moments).
///
/// Frame: x along the line from the left anchor, m. Loads are totals over the line's
/// parallel cables, N.
#include <optional>
#include <vector>

#include "cafes/models/rig.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/planner/design/greenhouse.hpp"

namespace cafes::design {

/// Supports along a line and the spans they make.
struct Layout {
  std::vector<double> supports_m;
  std::vector<double> bounds_m;  ///< 0, supports..., L
  double max_span_m = 0;
};

Layout make_layout(double L, std::vector<double> supports);

/// Fewest supports at `posts` (interior, sorted) so no span exceeds `max_span`: from the
/// left anchor, always jump to the farthest post within reach (optimal for this
/// covering problem). nullopt when some gap between posts is longer.
std::optional<std::vector<double>> greedy_supports(double L, const std::vector<double>& posts, double max_span);

/// For each achievable support count, the layout with the smallest longest span
/// (ties: fewest supports). Sorted by support count, longest span decreasing.
std::vector<Layout> candidate_layouts(double L, const std::vector<double>& posts);

/// Constants of one house shared by every line.
struct House {
  const Greenhouse* g = nullptr;
  double L = 0, lo = 0, hi = 0, pitch = 0;   ///< length, CAFE-centre travel [lo, hi], centre pitch, m
  double load_N = 0, w_N_per_m = 0, mass_kg = 0;
  double holding_N = 0, accel_mps2 = 0;
  std::vector<double> posts;  ///< interior posts, m
  std::vector<Layout> layouts;
  double n_fit = 0;           ///< most CAFEs that fit on a line (a whole number; a double, it can be huge)
};

House make_house(const Greenhouse& g);

/// Makes a placement feasible: sorted, inside [lo, hi], neighbours ≥ pitch apart,
/// and off the supports (a CAFE exactly on a support is moved 1 µm).
std::vector<double> normalise(const House& h, const Layout& layout, std::vector<double> x);

/// One CAFE (with its payload) at each position.
std::vector<PointLoad> loads_at(const House& h, const std::vector<double>& x);

/// Largest taut-string moment along the line for CAFEs at `x`, N·m.
double layout_moment(const House& h, const Layout& layout, const std::vector<double>& x);
/// Taut-string moment at x_m for CAFEs at `x`, N·m.
double moment_at(const House& h, const Layout& layout, const std::vector<double>& x, double x_m);
/// Largest end reaction of any span for CAFEs at `x`, N.
double layout_shear(const House& h, const Layout& layout, const std::vector<double>& x);

/// n CAFEs evenly spaced at i·L/(n+1).
std::vector<double> even_placement(const House& h, int n);
/// The analytic worst case: the packed train in the span where it makes the largest
/// moment, at its optimal position; CAFEs that do not fit wait at the far end.
std::vector<double> analytic_placement(const House& h, const Layout& layout, int n);
/// The train packed against the left end of the longest span (steepest cable slope).
std::vector<double> tension_placement(const House& h, const Layout& layout, int n);

}  // namespace cafes::design
