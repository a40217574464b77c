// The paper's spring–mass chain (Cheng & Hughes, "CAFEs", Sec. "Dynamic System Model"):
// per cable T = k·max(0, L − L′) + T_pre on every segment, vertical equilibrium of every
// CAFE node with x fixed; static equilibrium by Newton with the analytic tridiagonal
// Jacobian and the energy line search of sag_detail::newton().
#include <algorithm>
#include <cmath>

#include "cafes/core/error.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/models/detail/cable_law.hpp"
#include "cafes/models/detail/sag_internal.hpp"

namespace cafes {

namespace {

using cable_law::elongation;
using sag_detail::Line;

}  // namespace

SagResult solve_sag_paper(const Rig& rig, const std::vector<PointLoad>& loads) {
  const Line line = sag_detail::build_line(rig, loads);
  SagResult r;
  sag_detail::prepare(r, line);
  const double cos_t = std::cos(rig.incline_rad);
  const double k = rig.cables.count * rig.paper_stiffness_N_per_m();  // total over cables, N/m
  const double Tp = rig.cables.count * rig.cables.pretension_N;       // total pretension, N
  CAFES_REQUIRE(k > 0 && Tp > 0, "k = " << k << " N/m, pretension = " << Tp << " N");
  const std::size_t n = line.nodes.size();

  std::vector<double> x(n), w(n), z(n, 0.0), zt(n), res(n), diag(n), off(n), rhs(n), step(n), moments;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = line.nodes[i].x_m;
    w[i] = line.nodes[i].weight_N * cos_t;  // load across the chord, N
  }
  auto tension = [&](double dx, double dz) {
    const double L = std::hypot(dx, dz);
    return cable_law::paper(k, Tp, elongation(dx, dz, L)).T_N;
  };
  // Length and elongation of the span's segments [p, q) in one state (current or trial),
  // kept until that state changes: the energy of a trial and the forces there (in the
  // line search, or once it is accepted) use the same ones.
  std::vector<double> length(n), stretch(n);
  enum class Held { none, current, trial } held = Held::none;
  std::vector<char> final_stretch(n, 0);  // segment i's stretch is the solution's
  auto segments = [&](bool trial, std::size_t p, std::size_t q) {
    if (held == (trial ? Held::trial : Held::current)) return;
    const std::vector<double>& zz = trial ? zt : z;
    for (std::size_t i = p; i < q; ++i) {
      const double dx = x[i + 1] - x[i], dz = zz[i + 1] - zz[i], L = std::hypot(dx, dz);
      length[i] = L;
      stretch[i] = elongation(dx, dz, L);
    }
    held = trial ? Held::trial : Held::current;
  };
  // Potential energy of the span's nodes [p, q] (current or trial heights): springs +
  // pretension work + gravity.
  auto energy = [&](bool trial, std::size_t p, std::size_t q) {
    segments(trial, p, q);
    const std::vector<double>& zz = trial ? zt : z;
    double e = 0;
    for (std::size_t i = p; i < q; ++i) e += cable_law::paper_energy_J(k, Tp, stretch[i]);
    for (std::size_t i = p + 1; i < q; ++i) e += w[i] * zz[i];
    return e;
  };
  // Residual (net upward force on each free node) and the tridiagonal −Jacobian.
  auto assemble = [&](bool trial, std::size_t p, std::size_t q, bool with_jacobian) {
    segments(trial, p, q);
    const std::vector<double>& zz = trial ? zt : z;
    double worst = 0;
    for (std::size_t i = p + 1; i < q; ++i) res[i] = -w[i], diag[i] = 0;
    for (std::size_t i = p; i < q; ++i) {
      const double dx = x[i + 1] - x[i], dz = zz[i + 1] - zz[i], L = length[i];
      const cable_law::Tension law = cable_law::paper(k, Tp, stretch[i]);
      const double T = law.T_N;
      const double f = T * dz / L;  // pulls node i up when dz > 0, node i+1 down
      if (i > p) res[i] += f;
      if (i + 1 < q) res[i + 1] -= f;
      if (with_jacobian) {
        const double g = law.dT_dL_N_per_m * dz * dz / (L * L) + T * dx * dx / (L * L * L);
        if (i > p) diag[i] += g;
        if (i + 1 < q) diag[i + 1] += g;
        off[i] = -g;  // coupling between i and i+1 in −J
      }
    }
    for (std::size_t i = p + 1; i < q; ++i) worst = std::max(worst, std::abs(res[i]));
    return worst;
  };

  for (std::size_t s = 0; s + 1 < line.pinned.size(); ++s) {
    const std::size_t p = line.pinned[s], q = line.pinned[s + 1];
    if (q - p < 2) continue;  // no free node
    const double span = x[q] - x[p];
    // Initial guess: taut string z = −M/H.
    sag_detail::span_moments(x, w, p + 1, q - 1, 0.0, moments);
    double total_w = 0;
    double zmax = 0;
    for (double mo : moments) zmax = std::max(zmax, mo / Tp);
    const double scale = zmax > 0.1 * span ? 0.1 * span / zmax : 1.0;  // keep a slack guess sane
    for (std::size_t i = p + 1; i < q; ++i) z[i] = -scale * moments[i - p - 1] / Tp, total_w += w[i];
    z[p] = z[q] = 0;
    held = Held::none;
    const double force_tol = 1e-10 * (total_w + 1e-6 * Tp);
    auto imbalance = [&](bool trial, bool jacobian) { return assemble(trial, p, q, jacobian); };
    auto solve = [&] {
      // Thomas algorithm on −J·Δ = res (−J is symmetric, diagonally dominant).
      for (std::size_t i = p + 1; i < q; ++i) {
        double d = diag[i], b = res[i];
        if (i > p + 1) {
          const double c = off[i - 1] / diag[i - 1];
          d -= c * off[i - 1];
          b -= c * rhs[i - 1];
        }
        diag[i] = d, rhs[i] = b;
      }
      double max_step = 0;
      for (std::size_t i = q - 1; i > p; --i) {
        double b = rhs[i];
        if (i + 1 < q) b -= off[i] * step[i + 1];
        step[i] = b / diag[i];
        max_step = std::max(max_step, std::abs(step[i]));
      }
      return max_step;
    };
    auto try_step = [&](double alpha) {
      for (std::size_t i = p; i <= q; ++i) zt[i] = (i > p && i < q) ? z[i] + alpha * step[i] : z[i];
      if (held == Held::trial) held = Held::none;
    };
    auto span_energy = [&](bool trial) { return energy(trial, p, q); };
    auto accept = [&] {
      std::copy(zt.begin() + p, zt.begin() + q + 1, z.begin() + p);
      held = held == Held::trial ? Held::current : Held::none;
    };
    const sag_detail::NewtonResult nr =
        sag_detail::newton(imbalance, solve, try_step, span_energy, accept, force_tol, span);
    r.iterations += nr.iterations;
    r.converged = r.converged && nr.converged;
    r.max_residual_N = std::max(r.max_residual_N, nr.residual_N);
    for (std::size_t i = p + 1; i < q; ++i) r.node_sag_m[i] = -z[i] / cos_t;
    if (held == Held::current) std::fill(final_stretch.begin() + p, final_stretch.begin() + q, 1);
  }
  // Segment tensions (from the solution's elongations where they are held) and forces on
  // the pinned nodes (anchors, supports).
  for (std::size_t i = 0; i + 1 < n; ++i) {
    r.segment_tension_total_N[i] =
        final_stretch[i] ? cable_law::paper(k, Tp, stretch[i]).T_N : tension(x[i + 1] - x[i], z[i + 1] - z[i]);
  }
  auto pinned_force = [&](std::size_t i) {
    // A load sitting on a support (weight along and across the chord).
    double fx = -line.nodes[i].weight_N * std::sin(rig.incline_rad), fz = -line.nodes[i].weight_N * cos_t;
    if (i > 0) {
      const double dx = x[i - 1] - x[i], dz = z[i - 1] - z[i], L = std::hypot(dx, dz);
      fx += r.segment_tension_total_N[i - 1] * dx / L, fz += r.segment_tension_total_N[i - 1] * dz / L;
    }
    if (i + 1 < n) {
      const double dx = x[i + 1] - x[i], dz = z[i + 1] - z[i], L = std::hypot(dx, dz);
      fx += r.segment_tension_total_N[i] * dx / L, fz += r.segment_tension_total_N[i] * dz / L;
    }
    return std::hypot(fx, fz);
  };
  r.left_anchor_load_total_N = pinned_force(0);
  r.right_anchor_load_total_N = pinned_force(n - 1);
  for (std::size_t s = 1; s + 1 < line.pinned.size(); ++s) r.support_load_total_N[s - 1] = pinned_force(line.pinned[s]);
  sag_detail::finish(r, line);
  return r;
}

}  // namespace cafes
