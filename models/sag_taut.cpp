// Taut-string closed form of the static sag: z(x) = M(x)/H per span between supports.
#include <algorithm>
#include <cmath>

#include "cafes/core/error.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/models/sag.hpp"

namespace cafes {

double taut_string_sag(const Rig& rig, const std::vector<PointLoad>& loads, double at_m) {
  return taut_string_sag(rig, loads, at_m, rig.cables.count * rig.cables.pretension_N);
}

double taut_string_sag(const Rig& rig, const std::vector<PointLoad>& loads, double at_m, double H) {
  CAFES_REQUIRE(H > 0 && std::isfinite(H), "tension_N = " << H);
  const double S = rig.span_m;
  if (!(at_m > 0 && at_m < S)) return 0.0;
  // The span [a, b] holding at_m.
  double a = 0.0, b = S;
  for (double s : rig.supports_m) {
    if (s <= at_m) a = s;
    if (s >= at_m) {
      b = s;
      break;
    }
  }
  if (at_m <= a || at_m >= b) return 0.0;
  const double l = b - a, x = at_m - a;
  // Self-weight (total over cables, per metre of installed cable = per metre of chord).
  const double q = rig.cables.count * rig.cables.mass_per_m_kg * kGravity_mps2;
  double m = q * x * (l - x) / 2;
  for (const PointLoad& p : loads) {
    if (!(p.position_m > a && p.position_m < b)) continue;  // outside this span or on a support
    const double P = p.mass_kg * kGravity_mps2, xi = p.position_m - a;
    m += xi <= x ? P * xi * (l - x) / l : P * x * (l - xi) / l;
  }
  return m / H;
}

}  // namespace cafes
