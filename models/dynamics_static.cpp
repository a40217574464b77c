// The static solve of the dynamics: vertical force balance by Newton (tridiagonal
// analytic Jacobian), the static equilibrium, mechanical energy and segment tensions of a state.
#include <algorithm>
#include <cmath>

#include "cafes/core/error.hpp"
#include "cafes/models/detail/dynamics_forces.hpp"

namespace cafes {

namespace dynamics_detail {

/// Newton on the vertical force balance; returns z per vertical DOF.
Vec solve_static(const DynamicsModel& m, const Layout& lay, const Vec& x, const Vec& mass, Vec z0) {
  Vec y(std::max(lay.size, 2 * lay.V), 0.0);
  for (int d = 0; d < lay.V; ++d) y[lay.iz(d)] = z0.empty() ? 0.0 : z0[d];
  Piece dummy;
  std::vector<ChainNode> chain;
  Eval e;
  Vec jd, jl, ju, r, cp, dp;
  const Vec noT;
  const SegmentLaw law(m, lay.sub());
  for (int it = 0; it < 100; ++it) {
    build_chain(m, lay, dummy, 0.0, y.data(), &x, chain);
    chain_forces(m, lay, law, chain, noT, mass, false, e, &jd, &jl, &ju);
    // Solve J·Δ = −R over chain members (pinned members: identity, Δ = 0).
    const std::size_t K = chain.size();
    r.assign(K, 0.0);
    for (std::size_t s = 0; s < K; ++s) {
      if (chain[s].dof >= 0) {
        r[s] = -e.fz[chain[s].dof];
      } else {
        jd[s] = 1, jl[s] = 0, ju[s] = 0, r[s] = 0;
      }
    }
    // Thomas algorithm.
    cp.assign(K, 0.0);
    dp.assign(K, 0.0);
    cp[0] = ju[0] / jd[0];
    dp[0] = r[0] / jd[0];
    for (std::size_t s = 1; s < K; ++s) {
      const double den = jd[s] - jl[s] * cp[s - 1];
      cp[s] = ju[s] / den;
      dp[s] = (r[s] - jl[s] * dp[s - 1]) / den;
    }
    for (std::size_t s = K - 1; s-- > 0;) dp[s] -= cp[s] * dp[s + 1];
    double step = 0, scale = 0;
    for (std::size_t s = 0; s < K; ++s) {
      if (chain[s].dof < 0) continue;
      y[lay.iz(chain[s].dof)] += dp[s];
      step = std::max(step, std::abs(dp[s]));
      scale = std::max(scale, std::abs(y[lay.iz(chain[s].dof)]));
    }
    if (step <= 1e-15 + 1e-13 * scale) break;
  }
  return Vec(y.begin(), y.begin() + lay.V);
}

}  // namespace dynamics_detail

using namespace dynamics_detail;

DynamicsState static_equilibrium(const DynamicsModel& model, const std::vector<double>& x_m, double t_s) {
  const Layout lay = layout_of(model);
  CAFES_REQUIRE(static_cast<int>(x_m.size()) == lay.n, "positions " << x_m.size() << " for " << lay.n << " CAFEs");
  const Vec z = solve_static(model, lay, x_m, masses_at(model, t_s), {});
  DynamicsState s;
  s.t_s = t_s;
  s.z_m.assign(z.begin(), z.begin() + lay.n);
  s.zdot_mps.assign(lay.n, 0.0);
  s.node_z_m.assign(z.begin() + lay.n, z.end());
  s.node_zdot_mps.assign(lay.M, 0.0);
  s.x_m = x_m;
  s.xdot_mps.assign(lay.n, 0.0);
  if (lay.compliance) {
    s.clamp_point_m = x_m;
    s.clamp_point_mps.assign(lay.n, 0.0);
  }
  return s;
}

double mechanical_energy_J(const DynamicsModel& model, const DynamicsState& state) {
  const Layout lay = layout_of(model);
  const Vec mass = masses_at(model, state.t_s);
  Piece p;
  p.t0 = state.t_s;
  p.xr0 = state.x_m;
  p.vr.assign(lay.n, 0.0);
  p.mass = mass;
  if (lay.compliance) {
    p.a0 = state.clamp_point_m;
    p.va = state.clamp_point_mps;
  }
  Vec y = pack(lay, state);
  std::vector<ChainNode> chain;
  build_chain(model, lay, p, state.t_s, y.data(), nullptr, chain);
  Eval e;
  chain_forces(model, lay, SegmentLaw(model, lay.sub()), chain, {}, mass, false, e);
  double E = 0;
  for (int d = 0; d < lay.V; ++d) {
    const double zd = y[lay.ivz(d)];
    E += 0.5 * e.mz[d] * zd * zd + e.mz[d] * model.gravity_normal_mps2 * y[lay.iz(d)];
  }
  const int sub = lay.sub();
  for (std::size_t s = 0; s + 1 < chain.size(); ++s) {
    double dx = chain[s + 1].x - chain[s].x;
    if ((chain[s].dof < 0 || chain[s + 1].dof < 0) && std::abs(dx) < kMinPinnedChord_m) {
      dx = dx < 0 ? -kMinPinnedChord_m : kMinPinnedChord_m;
    }
    const double dz = chain[s + 1].z - chain[s].z;
    const double D = std::max(std::abs(dx), kTinyLength_m);
    E += segment_energy_J(model, D, dz, std::sqrt(dx * dx + dz * dz), sub);
  }
  if (lay.compliance) {
    for (int i = 0; i < lay.n; ++i) {
      const double a = state.clamp_point_m[i];
      const double u = a - state.x_m[i];
      E += 0.5 * mass[i] * state.xdot_mps[i] * state.xdot_mps[i] + 0.5 * strand_stiffness(model, a, state.clamp_point_mps[i]) * u * u +
           mass[i] * model.gravity_along_mps2 * state.x_m[i];
    }
  }
  return E;
}

std::vector<double> cafe_peak_segment_tension_N(const DynamicsModel& model, const DynamicsState& state) {
  const Layout lay = layout_of(model);
  Piece p;
  p.t0 = state.t_s;
  p.xr0 = state.x_m;
  p.vr = state.xdot_mps;
  p.mass = masses_at(model, state.t_s);
  if (lay.compliance) {
    p.a0 = state.clamp_point_m;
    p.va = state.clamp_point_mps;
  }
  const Vec y = pack(lay, state);
  Eval e;
  drive_forces(model, lay, p, state.t_s, y.data(), e);
  build_chain(model, lay, p, state.t_s, y.data(), nullptr, e.chain);
  chain_forces(model, lay, SegmentLaw(model, lay.sub()), e.chain, e.dT, p.mass, true, e);
  return e.cafe_tension;
}

}  // namespace cafes
