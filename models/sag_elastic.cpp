// The elastic cable model: tension-only EA/L₀ segments with pre-strain, cable
// self-weight lumped on cable nodes, CAFEs at material points of the cable, 2-D node
// force balance by Newton with the analytic block-tridiagonal stiffness matrix and the
// energy line search of sag_detail::newton().
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

#include "cafes/core/error.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/models/detail/cable_law.hpp"
#include "cafes/models/detail/sag_internal.hpp"

namespace cafes {

namespace {

using Mat2 = Eigen::Matrix2d;
using Vec2 = Eigen::Vector2d;

/// Segments longer than span / kSubdivisions get extra cable nodes (self-weight only).
constexpr double kSubdivisions = 16.0;

/// Reusable buffers for one span (sized to the longest span of a call).
struct Work {
  std::vector<double> x_ref, weight, l0, l_ref, wseg;  // per sub-node / per sub-segment
  std::vector<Vec2> pos, trial, res, y, step;
  std::vector<Mat2> diag, off, sinv;
  std::vector<double> tension, moments, w_across;
  std::vector<std::size_t> real_to_sub;
};

}  // namespace

SagResult solve_sag_elastic(const Rig& rig, const std::vector<PointLoad>& loads) {
  const sag_detail::Line line = sag_detail::build_line(rig, loads);
  SagResult r;
  sag_detail::prepare(r, line);
  const double sin_t = std::sin(rig.incline_rad), cos_t = std::cos(rig.incline_rad);
  const Vec2 gdir(-sin_t, -cos_t);  // gravity direction in the chord frame
  const double EA = rig.cables.count * rig.axial_stiffness_N();   // total, N
  const double Tp = rig.cables.count * rig.cables.pretension_N;   // total pretension, N
  const double q = rig.cables.count * rig.cables.mass_per_m_kg * kGravity_mps2;  // N per m of cable
  CAFES_REQUIRE(EA > 0 && Tp > 0 && q >= 0, "EA = " << EA << " N, pretension = " << Tp << " N, w = " << q);
  const std::size_t n = line.nodes.size();
  std::vector<double> node_sag(n, 0.0);
  Work wk;
  Vec2 from_left_span = Vec2::Zero();  // force on the support at the right end of the previous span

  // Force on the node at the start (a) / end (b) of sub-segment j from that segment,
  // including the half of the segment's weight the lumping put on the node.
  auto end_force = [&](std::size_t j, bool at_start) -> Vec2 {
    const Vec2 d = wk.pos[j + 1] - wk.pos[j];
    const Vec2 u = d / d.norm();
    return (at_start ? 1.0 : -1.0) * wk.tension[j] * u + 0.5 * wk.wseg[j] * gdir;
  };

  for (std::size_t s = 0; s + 1 < line.pinned.size(); ++s) {
    const std::size_t p = line.pinned[s], pq = line.pinned[s + 1];
    const double span = line.nodes[pq].x_m - line.nodes[p].x_m;
    // --- sub-nodes of this span
    wk.x_ref.clear(), wk.weight.clear(), wk.real_to_sub.clear();
    const double lmax = q > 0 ? span / kSubdivisions : span * 2;
    // Positions relative to the span's left end (keeps rounding at the span's scale).
    const double origin = line.nodes[p].x_m;
    for (std::size_t i = p; i < pq; ++i) {
      wk.real_to_sub.push_back(wk.x_ref.size());
      const double xa = line.nodes[i].x_m - origin, xb = line.nodes[i + 1].x_m - origin;
      const int parts = std::max(1, static_cast<int>(std::ceil((xb - xa) / lmax - 1e-9)));
      for (int k = 0; k < parts; ++k) {
        wk.x_ref.push_back(xa + (xb - xa) * k / parts);
        wk.weight.push_back(k == 0 && i > p ? line.nodes[i].weight_N : 0.0);
      }
    }
    wk.real_to_sub.push_back(wk.x_ref.size());
    wk.x_ref.push_back(line.nodes[pq].x_m - origin);
    wk.weight.push_back(0.0);
    const std::size_t m = wk.x_ref.size() - 1;  // sub-segments; free nodes 1..m-1
    wk.l_ref.resize(m), wk.l0.resize(m), wk.wseg.resize(m), wk.tension.resize(m);
    double max_axial = 0;  // largest segment stiffness EA/L₀, N/m
    for (std::size_t j = 0; j < m; ++j) {
      wk.l_ref[j] = wk.x_ref[j + 1] - wk.x_ref[j];
      wk.l0[j] = cable_law::rest_length_m(wk.l_ref[j], Tp, EA);
      wk.wseg[j] = q * wk.l_ref[j];
      max_axial = std::max(max_axial, EA / wk.l0[j]);
    }
    double total_w = 0;
    for (std::size_t j = 0; j <= m; ++j) {
      if (j > 0) wk.weight[j] += 0.5 * wk.wseg[j - 1] * (j < m ? 1.0 : 0.0);
      if (j < m && j > 0) wk.weight[j] += 0.5 * wk.wseg[j];
      total_w += wk.weight[j];
    }
    if (m < 2) {
      // No free node: the straight cable carries its own weight only.
      for (std::size_t j = 0; j < m; ++j) wk.tension[j] = Tp;
    }
    wk.pos.resize(m + 1), wk.trial.resize(m + 1), wk.res.resize(m + 1), wk.y.resize(m + 1), wk.step.resize(m + 1);
    wk.diag.resize(m + 1), wk.off.resize(m + 1), wk.sinv.resize(m + 1);
    // --- initial guess: taut string across the chord
    {
      wk.w_across.resize(m + 1);
      for (std::size_t j = 0; j <= m; ++j) wk.w_across[j] = wk.weight[j] * cos_t;
      std::vector<double>& mom = wk.moments;
      if (m >= 2) sag_detail::span_moments(wk.x_ref, wk.w_across, 1, m - 1, 0.0, mom);
      // A slack cable would sag far beyond the taut-string estimate's validity: keep
      // the first guess within 10 % of the span and let Newton do the rest.
      double zmax = 0;
      for (std::size_t j = 1; j < m; ++j) zmax = std::max(zmax, mom[j - 1] / Tp);
      const double scale = zmax > 0.1 * span ? 0.1 * span / zmax : 1.0;
      for (std::size_t j = 0; j <= m; ++j) {
        const double z = (j > 0 && j < m) ? -scale * mom[j - 1] / Tp : 0.0;
        wk.pos[j] = Vec2(wk.x_ref[j], z);
      }
    }
    auto energy = [&](const std::vector<Vec2>& P) {
      double e = 0;
      for (std::size_t j = 0; j < m; ++j) {
        e += cable_law::elastic_energy_J(EA, wk.l0[j], (P[j + 1] - P[j]).norm());
      }
      for (std::size_t j = 1; j < m; ++j) e -= wk.weight[j] * gdir.dot(P[j]);
      return e;
    };
    // Residual (net force on each free node) and the stiffness matrix K = −∂R/∂P.
    auto assemble = [&](const std::vector<Vec2>& P, bool with_jacobian) {
      for (std::size_t j = 1; j < m; ++j) {
        wk.res[j] = wk.weight[j] * gdir;
        if (with_jacobian) wk.diag[j].setZero();
      }
      for (std::size_t j = 0; j < m; ++j) {
        const Vec2 d = P[j + 1] - P[j];
        const double L = d.norm();
        const Vec2 u = d / L;
        const cable_law::Tension law = cable_law::elastic(EA, wk.l0[j], L);
        const double T = law.T_N;
        wk.tension[j] = T;
        if (j > 0) wk.res[j] += T * u;
        if (j + 1 < m) wk.res[j + 1] -= T * u;
        if (with_jacobian) {
          const double ka = law.dT_dL_N_per_m > 0 ? law.dT_dL_N_per_m : 1e-9 * EA / wk.l0[j];
          const Mat2 uu = u * u.transpose();
          const Mat2 K = ka * uu + (std::max(T, 1e-9 * Tp) / L) * (Mat2::Identity() - uu);
          if (j > 0) wk.diag[j] += K;
          if (j + 1 < m) wk.diag[j + 1] += K;
          wk.off[j] = -K;  // coupling of nodes j and j+1
        }
      }
      double worst = 0;
      for (std::size_t j = 1; j < m; ++j) worst = std::max(worst, wk.res[j].cwiseAbs().maxCoeff());
      return worst;
    };

    if (m >= 2) {
      // Force tolerance: relative to the loads, but not below what rounding of the
      // positions (span · ε) allows through the stiffest segment.
      const double force_tol = 1e-10 * (total_w + 1e-6 * Tp) + 64 * 2.2e-16 * span * max_axial;
      auto imbalance = [&](bool trial, bool jacobian) { return assemble(trial ? wk.trial : wk.pos, jacobian); };
      auto solve = [&] {
        // Block LDLᵀ (block Thomas) on K·Δ = R; K is symmetric positive definite.
        for (std::size_t j = 1; j < m; ++j) {
          Mat2 S = wk.diag[j];
          Vec2 y = wk.res[j];
          if (j > 1) {
            const Mat2 C = wk.off[j - 1] * wk.sinv[j - 1];  // off is symmetric
            S -= C * wk.off[j - 1];
            y -= C * wk.y[j - 1];
          }
          wk.sinv[j] = S.inverse();
          wk.y[j] = y;
        }
        double max_step = 0;
        for (std::size_t j = m - 1; j >= 1; --j) {
          Vec2 b = wk.y[j];
          if (j + 1 < m) b -= wk.off[j] * wk.step[j + 1];
          wk.step[j] = wk.sinv[j] * b;
          max_step = std::max(max_step, wk.step[j].cwiseAbs().maxCoeff());
        }
        return max_step;
      };
      wk.trial[0] = wk.pos[0], wk.trial[m] = wk.pos[m];
      auto try_step = [&](double alpha) {
        for (std::size_t j = 1; j < m; ++j) wk.trial[j] = wk.pos[j] + alpha * wk.step[j];
      };
      auto span_energy = [&](bool trial) { return energy(trial ? wk.trial : wk.pos); };
      auto accept = [&] { std::swap(wk.pos, wk.trial); };
      const sag_detail::NewtonResult nr =
          sag_detail::newton(imbalance, solve, try_step, span_energy, accept, force_tol, span);
      r.iterations += nr.iterations;
      r.converged = r.converged && nr.converged;
      r.max_residual_N = std::max(r.max_residual_N, nr.residual_N);  // wk.tension: the solution's
    }

    // --- results of this span
    // 0 − y rather than −y: the pinned ends (y = 0) get sag +0, not −0
    for (std::size_t i = p; i <= pq; ++i) node_sag[i] = 0.0 - wk.pos[wk.real_to_sub[i - p]].y() / cos_t;
    for (std::size_t i = p; i < pq; ++i) {
      double tmax = 0;
      for (std::size_t j = wk.real_to_sub[i - p]; j < wk.real_to_sub[i - p + 1]; ++j) {
        tmax = std::max({tmax, end_force(j, true).norm(), end_force(j, false).norm()});
        // Largest sag on the sub-segment: chord between its nodes plus the parabolic bulge.
        const double sa = -wk.pos[j].y() / cos_t, sb = -wk.pos[j + 1].y() / cos_t;
        double best = std::max(sa, sb), t_best = sa >= sb ? 0.0 : 1.0;
        if (wk.wseg[j] > 0 && wk.tension[j] > 0) {
          const double beta = q * wk.l_ref[j] * wk.l_ref[j] / (8 * wk.tension[j]);  // vertical bulge at mid, m
          const double t = 0.5 + (sb - sa) / (8 * beta);
          if (t > 0 && t < 1) {
            const double v = sa + (sb - sa) * t + 4 * beta * t * (1 - t);
            if (v > best) best = v, t_best = t;
          }
        }
        if (best > r.max_sag_m) {
          r.max_sag_m = best;
          r.max_sag_position_m = origin + wk.x_ref[j] + t_best * wk.l_ref[j];
        }
      }
      r.segment_tension_total_N[i] = tmax;
    }
    // Forces on the span's ends (anchor or support).
    const Vec2 on_left = end_force(0, true), on_right = end_force(m - 1, false);
    if (s == 0) r.left_anchor_load_total_N = on_left.norm();
    if (s + 2 == line.pinned.size()) r.right_anchor_load_total_N = on_right.norm();
    if (s > 0) {
      // Support s: the span on its left, this span, and a load standing on it.
      r.support_load_total_N[s - 1] = (from_left_span + on_left + line.nodes[p].weight_N * gdir).norm();
    }
    from_left_span = on_right;
  }
  r.node_sag_m = node_sag;
  sag_detail::finish(r, line);
  return r;
}

}  // namespace cafes
