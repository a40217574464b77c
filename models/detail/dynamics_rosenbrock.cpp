// The linearly implicit stepper of the stiff dynamics (models/detail/dynamics_rosenbrock.hpp).
#include "cafes/models/detail/dynamics_rosenbrock.hpp"

#include <algorithm>
#include <cmath>

namespace cafes::dynamics_detail {

namespace {
constexpr double kPerturbZ_m = 1e-8;     ///< finite-difference step on z, m
constexpr double kPerturbV_mps = 1e-7;   ///< on ż, m/s
constexpr double kPerturbT_s = 1e-7;     ///< on t, s
}  // namespace

void StiffSystem::rhs(const Vec& y, Vec& dy, double t) const { (*system)(&y[0], &dy[0], t); }

void StiffSystem::jacobian(const Vec& y, double t, const Vec& f0, ChainJacobian& J) const {
  const Layout& lay = system->lay;
  const int V = lay.V;
  // chain order of the DOFs (the evaluation of f0 built the chain)
  system->evaluate(&y[0], t);
  J.order.clear();
  for (const ChainNode& c : system->eval.chain) {
    if (c.dof >= 0) J.order.push_back(c.dof);
  }
  const int K = static_cast<int>(J.order.size());
  for (Vec* v : {&J.Ad, &J.Al, &J.Au, &J.Bd, &J.Bl, &J.Bu}) v->assign(K, 0.0);
  J.dfdt.assign(2 * V, 0.0);
  Vec yp = y, fp(y.size());
  for (int block = 0; block < 2; ++block) {
    const double h = block == 0 ? kPerturbZ_m : kPerturbV_mps;
    Vec& D = block == 0 ? J.Ad : J.Bd;
    Vec& L = block == 0 ? J.Al : J.Bl;
    Vec& U = block == 0 ? J.Au : J.Bu;
    const auto slot = [&](int dof) { return block == 0 ? lay.iz(dof) : lay.ivz(dof); };
    for (int colour = 0; colour < 3; ++colour) {
      for (int k = colour; k < K; k += 3) yp[slot(J.order[k])] += h;
      rhs(yp, fp, t);
      for (int k = colour; k < K; k += 3) {
        yp[slot(J.order[k])] = y[slot(J.order[k])];
        // column k: rows k−1, k, k+1 of ∂a/∂(z or ż)
        const auto da = [&](int row) { return (fp[lay.ivz(J.order[row])] - f0[lay.ivz(J.order[row])]) / h; };
        D[k] = da(k);
        if (k > 0) U[k - 1] = da(k - 1);
        if (k + 1 < K) L[k + 1] = da(k + 1);
      }
    }
  }
  rhs(y, fp, t + kPerturbT_s);
  for (int i = 0; i < 2 * V; ++i) J.dfdt[i] = (fp[i] - f0[i]) / kPerturbT_s;
}

void ChainRosenbrock4::resize(std::size_t n) {
  for (Vec* v : {&dxdt_, &dxdtnew_, &xtmp_, &g1_, &g2_, &g3_, &g4_, &g5_, &cont3_, &cont4_}) {
    if (v->size() != n) v->resize(n, false);
  }
}

void ChainRosenbrock4::solve(Vec& b, double dt) {
  const int K = static_cast<int>(J_.order.size());
  const int V = static_cast<int>(b.size() / 2);
  const double c = 1.0 / (c_.gamma * dt);
  tri_a_.resize(K), tri_b_.resize(K), tri_c_.resize(K), tri_r_.resize(K);
  // (c²I − cB − A)·u = g + (cI − B)·f, f = b[z block], g = b[ż block], in chain order
  for (int k = 0; k < K; ++k) {
    const int d = J_.order[k];
    tri_a_[k] = -c * J_.Bl[k] - J_.Al[k];
    tri_b_[k] = c * c - c * J_.Bd[k] - J_.Ad[k];
    tri_c_[k] = -c * J_.Bu[k] - J_.Au[k];
    double Bf = J_.Bd[k] * b[d];
    if (k > 0) Bf += J_.Bl[k] * b[J_.order[k - 1]];
    if (k + 1 < K) Bf += J_.Bu[k] * b[J_.order[k + 1]];
    tri_r_[k] = b[V + d] + c * b[d] - Bf;
  }
  // Thomas algorithm (forward elimination, back substitution)
  for (int k = 1; k < K; ++k) {
    const double w = tri_a_[k] / tri_b_[k - 1];
    tri_b_[k] -= w * tri_c_[k - 1];
    tri_r_[k] -= w * tri_r_[k - 1];
  }
  for (int k = K - 1; k >= 0; --k) {
    const double next = k + 1 < K ? tri_r_[k + 1] : 0.0;  // tri_r_ holds u from k + 1 on
    tri_r_[k] = (tri_r_[k] - (k + 1 < K ? tri_c_[k] * next : 0.0)) / tri_b_[k];
  }
  for (int k = 0; k < K; ++k) {
    const int d = J_.order[k];
    const double u = tri_r_[k];
    b[V + d] = c * u - b[d];
    b[d] = u;
  }
}

void ChainRosenbrock4::do_step(const StiffSystem& sys, const state_type& x, time_type t, state_type& xout, time_type dt,
                               state_type& xerr) {
  // Odeint's rosenbrock4::do_step, with solve() for lu_substitute.
  const std::size_t n = x.size();
  resize(n);
  sys.rhs(x, dxdt_, t);
  sys.jacobian(x, t, dxdt_, J_);
  ++jacobians_;
  const auto& dfdt = J_.dfdt;
  for (std::size_t i = 0; i < n; ++i) g1_[i] = dxdt_[i] + dt * c_.d1 * dfdt[i];
  solve(g1_, dt);

  for (std::size_t i = 0; i < n; ++i) xtmp_[i] = x[i] + c_.a21 * g1_[i];
  sys.rhs(xtmp_, dxdtnew_, t + c_.c2 * dt);
  for (std::size_t i = 0; i < n; ++i) g2_[i] = dxdtnew_[i] + dt * c_.d2 * dfdt[i] + c_.c21 * g1_[i] / dt;
  solve(g2_, dt);

  for (std::size_t i = 0; i < n; ++i) xtmp_[i] = x[i] + c_.a31 * g1_[i] + c_.a32 * g2_[i];
  sys.rhs(xtmp_, dxdtnew_, t + c_.c3 * dt);
  for (std::size_t i = 0; i < n; ++i) {
    g3_[i] = dxdtnew_[i] + dt * c_.d3 * dfdt[i] + (c_.c31 * g1_[i] + c_.c32 * g2_[i]) / dt;
  }
  solve(g3_, dt);

  for (std::size_t i = 0; i < n; ++i) xtmp_[i] = x[i] + c_.a41 * g1_[i] + c_.a42 * g2_[i] + c_.a43 * g3_[i];
  sys.rhs(xtmp_, dxdtnew_, t + c_.c4 * dt);
  for (std::size_t i = 0; i < n; ++i) {
    g4_[i] = dxdtnew_[i] + dt * c_.d4 * dfdt[i] + (c_.c41 * g1_[i] + c_.c42 * g2_[i] + c_.c43 * g3_[i]) / dt;
  }
  solve(g4_, dt);

  for (std::size_t i = 0; i < n; ++i) {
    xtmp_[i] = x[i] + c_.a51 * g1_[i] + c_.a52 * g2_[i] + c_.a53 * g3_[i] + c_.a54 * g4_[i];
  }
  sys.rhs(xtmp_, dxdtnew_, t + dt);
  for (std::size_t i = 0; i < n; ++i) {
    g5_[i] = dxdtnew_[i] + (c_.c51 * g1_[i] + c_.c52 * g2_[i] + c_.c53 * g3_[i] + c_.c54 * g4_[i]) / dt;
  }
  solve(g5_, dt);

  for (std::size_t i = 0; i < n; ++i) xtmp_[i] += g5_[i];
  sys.rhs(xtmp_, dxdtnew_, t + dt);
  for (std::size_t i = 0; i < n; ++i) {
    xerr[i] = dxdtnew_[i] + (c_.c61 * g1_[i] + c_.c62 * g2_[i] + c_.c63 * g3_[i] + c_.c64 * g4_[i] + c_.c65 * g5_[i]) / dt;
  }
  solve(xerr, dt);
  for (std::size_t i = 0; i < n; ++i) xout[i] = xtmp_[i] + xerr[i];
}

void ChainRosenbrock4::prepare_dense_output() {
  const std::size_t n = g1_.size();
  for (std::size_t i = 0; i < n; ++i) {
    cont3_[i] = c_.d21 * g1_[i] + c_.d22 * g2_[i] + c_.d23 * g3_[i] + c_.d24 * g4_[i] + c_.d25 * g5_[i];
    cont4_[i] = c_.d31 * g1_[i] + c_.d32 * g2_[i] + c_.d33 * g3_[i] + c_.d34 * g4_[i] + c_.d35 * g5_[i];
  }
}

void ChainRosenbrock4::calc_state(time_type t, state_type& x, const state_type& x_old, time_type t_old,
                                  const state_type& x_new, time_type t_new) const {
  const std::size_t n = g1_.size();
  const double s = (t - t_old) / (t_new - t_old), s1 = 1.0 - s;
  for (std::size_t i = 0; i < n; ++i) x[i] = x_old[i] * s1 + s * (x_new[i] + s1 * (cont3_[i] + s * cont4_[i]));
}

}  // namespace cafes::dynamics_detail
