#include "cafes/models/sag.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "cafes/core/error.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/models/detail/sag_internal.hpp"

namespace cafes {

namespace sag_detail {

Line build_line(const Rig& rig, const std::vector<PointLoad>& loads) {
  const double S = rig.span_m;
  CAFES_REQUIRE(std::isfinite(S) && S > 0, "span_m = " << S);
  for (std::size_t i = 0; i < loads.size(); ++i) {
    const PointLoad& p = loads[i];
    CAFES_REQUIRE(std::isfinite(p.position_m) && p.position_m > 0 && p.position_m < S,
                  "load " << i << " at " << p.position_m << " m is outside the span (0, " << S << ") m");
    CAFES_REQUIRE(std::isfinite(p.mass_kg) && p.mass_kg >= 0, "load " << i << " mass " << p.mass_kg << " kg");
  }
  // Loads closer than 1 µm (or 1e-9 of the span) act as one: far below anything
  // physical, and it keeps segments from becoming numerically degenerate.
  const double tol = std::max(1e-6, 1e-9 * S);
  Line line;
  std::vector<std::size_t> order(loads.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return loads[a].position_m < loads[b].position_m; });
  line.nodes.reserve(loads.size() + rig.supports_m.size() + 2);
  line.load_node.assign(loads.size(), 0);
  line.nodes.push_back({0.0, 0.0, true});
  std::size_t next_support = 0;
  auto add_node = [&](double x, double weight, bool pinned) {
    Node& last = line.nodes.back();
    if (x - last.x_m <= tol) {
      last.weight_N += weight;
      last.pinned = last.pinned || pinned;
      if (pinned) last.x_m = x;
    } else {
      line.nodes.push_back({x, weight, pinned});
    }
    return line.nodes.size() - 1;
  };
  for (std::size_t k : order) {
    const double x = loads[k].position_m;
    while (next_support < rig.supports_m.size() && rig.supports_m[next_support] <= x + tol) {
      add_node(rig.supports_m[next_support++], 0.0, true);
    }
    line.load_node[k] = add_node(x, loads[k].mass_kg * kGravity_mps2, false);
  }
  while (next_support < rig.supports_m.size()) add_node(rig.supports_m[next_support++], 0.0, true);
  add_node(S, 0.0, true);
  // A load merged into an anchor would have failed the range check; one merged into a
  // support is carried by it.
  for (std::size_t i = 0; i < line.nodes.size(); ++i) {
    if (line.nodes[i].pinned) line.pinned.push_back(i);
  }
  return line;
}

void prepare(SagResult& r, const Line& line) {
  const std::size_t n = line.nodes.size();
  r.node_position_m.resize(n);
  for (std::size_t i = 0; i < n; ++i) r.node_position_m[i] = line.nodes[i].x_m;
  r.node_sag_m.assign(n, 0.0);
  r.segment_tension_total_N.assign(n - 1, 0.0);
  r.support_load_total_N.assign(line.pinned.size() - 2, 0.0);
  r.max_sag_m = 0;
  r.max_sag_position_m = 0;
  r.iterations = 0;
  r.converged = true;
  r.max_residual_N = 0;
}

void finish(SagResult& r, const Line& line) {
  r.sag_m.resize(line.load_node.size());
  for (std::size_t k = 0; k < line.load_node.size(); ++k) r.sag_m[k] = r.node_sag_m[line.load_node[k]];
  for (std::size_t i = 0; i < r.node_sag_m.size(); ++i) {
    if (r.node_sag_m[i] > r.max_sag_m) {
      r.max_sag_m = r.node_sag_m[i];
      r.max_sag_position_m = r.node_position_m[i];
    }
  }
  r.max_tension_total_N = r.segment_tension_total_N.empty()
                        ? 0.0
                        : *std::max_element(r.segment_tension_total_N.begin(), r.segment_tension_total_N.end());
  r.anchor_load_total_N = std::max(r.left_anchor_load_total_N, r.right_anchor_load_total_N);
}

void span_moments(const std::vector<double>& x, const std::vector<double>& w, std::size_t first, std::size_t last,
                  double q, std::vector<double>& out) {
  // Nodes first-1 and last+1 are the span's supports.
  const double x0 = x[first - 1], x1 = x[last + 1], l = x1 - x0;
  out.assign(last - first + 1, 0.0);
  double moment_about_right = q * l * l / 2;
  for (std::size_t i = first; i <= last; ++i) moment_about_right += w[i] * (x1 - x[i]);
  double shear = moment_about_right / l;  // left reaction
  double m = 0.0, xp = x0;
  for (std::size_t i = first; i <= last; ++i) {
    const double dx = x[i] - xp;
    m += shear * dx - q * dx * dx / 2;
    shear -= q * dx + w[i];
    out[i - first] = m;
    xp = x[i];
  }
}

}  // namespace sag_detail

SagResult solve_sag(const Rig& rig, const std::vector<PointLoad>& loads) {
  return rig.sag_model == SagModel::paper ? solve_sag_paper(rig, loads) : solve_sag_elastic(rig, loads);
}

std::vector<std::pair<double, double>> sag_profile(const Rig& rig, const SagResult& r, int per_segment) {
  std::vector<std::pair<double, double>> out;
  const std::size_t nodes = r.node_position_m.size();
  if (nodes == 0) return out;
  const double q = rig.sag_model == SagModel::elastic ? rig.cables.count * rig.cables.mass_per_m_kg * kGravity_mps2 : 0.0;
  const int steps = q > 0 ? std::max(1, per_segment) : 1;
  out.emplace_back(r.node_position_m[0], r.node_sag_m[0]);
  for (std::size_t j = 0; j + 1 < nodes; ++j) {
    const double xa = r.node_position_m[j], xb = r.node_position_m[j + 1];
    const double sa = r.node_sag_m[j], sb = r.node_sag_m[j + 1], l = xb - xa;
    const double T = j < r.segment_tension_total_N.size() ? r.segment_tension_total_N[j] : 0.0;
    const double beta = q > 0 && T > 0 ? q * l * l / (8 * T) : 0.0;
    for (int k = 1; k <= steps; ++k) {
      const double t = static_cast<double>(k) / steps;
      out.emplace_back(xa + t * l, sa + (sb - sa) * t + 4 * beta * t * (1 - t));
    }
  }
  return out;
}

}  // namespace cafes
