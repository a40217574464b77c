// The estimation problems of `cafes calibrate` (control/calibration_problem.hpp).
#include "cafes/control/calibration_problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "cafes/core/error.hpp"

namespace cafes::control {

std::vector<double> least_squares_covariance(const std::vector<double>& J, const std::vector<double>& r, int n) {
  const int m = static_cast<int>(r.size());
  CAFES_REQUIRE(static_cast<int>(J.size()) == m * n, J.size() << " Jacobian entries for " << m << " x " << n);
  Eigen::MatrixXd JtJ = Eigen::MatrixXd::Zero(n, n);
  double rr = 0;
  for (int k = 0; k < m; ++k) {
    const double* row = &J[static_cast<std::size_t>(k) * n];
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b <= a; ++b) JtJ(a, b) += row[a] * row[b];
    }
    rr += r[k] * r[k];
  }
  JtJ = JtJ.selfadjointView<Eigen::Lower>();
  const double s2 = m > n ? rr / (m - n) : std::numeric_limits<double>::infinity();
  // Parameters the data do not touch (zero column) are left out of the inverse.
  std::vector<int> used;
  for (int a = 0; a < n; ++a) {
    if (JtJ(a, a) > 0) used.push_back(a);
  }
  std::vector<double> cov(static_cast<std::size_t>(n) * n, 0.0);
  for (int a = 0; a < n; ++a) {
    if (JtJ(a, a) <= 0) cov[a * n + a] = std::numeric_limits<double>::infinity();
  }
  if (used.empty()) return cov;
  const int u = static_cast<int>(used.size());
  Eigen::MatrixXd A(u, u);
  for (int a = 0; a < u; ++a) {
    for (int b = 0; b < u; ++b) A(a, b) = JtJ(used[a], used[b]);
  }
  // Equilibrate before inverting (the parameters have different units).
  Eigen::VectorXd D = A.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd As = D.asDiagonal() * A * D.asDiagonal();
  const Eigen::MatrixXd inv = D.asDiagonal() * As.completeOrthogonalDecomposition().pseudoInverse() * D.asDiagonal();
  for (int a = 0; a < u; ++a) {
    for (int b = 0; b < u; ++b) cov[used[a] * n + used[b]] = s2 * inv(a, b);
  }
  return cov;
}

// ---------------------------------------------------------------- kinematics

KinematicProblem::KinematicProblem(std::vector<std::vector<CamStart>> starts, std::vector<PositionSample> samples,
                                   double speed_mps, double delay_s, std::vector<double> x0_m)
    : starts_(std::move(starts)), samples_(std::move(samples)) {
  CAFES_REQUIRE(x0_m.size() == starts_.size(), x0_m.size() << " start positions for " << starts_.size() << " CAFEs");
  CAFES_REQUIRE(speed_mps > 0 && delay_s >= 0, "speed " << speed_mps << ", delay " << delay_s);
  for (auto& s : starts_) {
    std::stable_sort(s.begin(), s.end(), [](const CamStart& a, const CamStart& b) { return a.start_s < b.start_s; });
  }
  for (const PositionSample& s : samples_) {
    CAFES_REQUIRE(s.cafe >= 0 && s.cafe < static_cast<int>(starts_.size()), "sample of CAFE " << s.cafe);
  }
  start_ = {speed_mps, delay_s};
  start_.insert(start_.end(), x0_m.begin(), x0_m.end());
}

void KinematicProblem::bounds(double* lo, double* hi) const {
  lo[0] = 0.2 * start_[0], hi[0] = 5 * start_[0];
  lo[1] = 0, hi[1] = 5;
  for (int i = 2; i < parameters(); ++i) lo[i] = -1e6, hi[i] = 1e6;
}

void KinematicProblem::position(const double* p, int cafe, double t, double& x, double& dx_dv, double& dx_dd) const {
  const double v = p[0], d = p[1];
  double travelled = 0;  // ∫ dir dτ over [0, t]
  int dir = 0;
  double from = 0;
  for (const CamStart& c : starts_[cafe]) {
    const double e = c.start_s + d;
    if (e > t) break;
    travelled += dir * (e - from);
    from = e;
    dir = direction(c.clamp);
  }
  travelled += dir * (t - from);
  x = p[2 + cafe] + v * travelled;
  dx_dv = travelled;
  dx_dd = -v * dir;  // every effect up to t shifts by d: the last direction's stretch shrinks
}

void KinematicProblem::residual(const double* p, double* r) const {
  double dv, dd;
  for (std::size_t k = 0; k < samples_.size(); ++k) {
    double x;
    position(p, samples_[k].cafe, samples_[k].t_s, x, dv, dd);
    r[k] = samples_[k].x_m - x;
  }
}

void KinematicProblem::jacobian(const double* p, double* J) const {
  const int n = parameters();
  for (std::size_t k = 0; k < samples_.size(); ++k) {
    double x, dv, dd;
    position(p, samples_[k].cafe, samples_[k].t_s, x, dv, dd);
    double* row = J + k * n;
    std::fill(row, row + n, 0.0);
    row[0] = -dv;
    row[1] = -dd;
    row[2 + samples_[k].cafe] = -1;
  }
}

std::vector<Knot> KinematicProblem::trajectory(const double* p, int cafe, double t_end_s) const {
  const double v = p[0], d = p[1];
  std::vector<Knot> k{{0.0, p[2 + cafe]}};
  int dir = 0;
  for (const CamStart& c : starts_[cafe]) {
    const double e = std::max(c.start_s + d, k.back().t_s);
    if (e >= t_end_s) break;
    if (direction(c.clamp) == dir) continue;
    if (e > k.back().t_s) k.push_back({e, k.back().position_m + dir * v * (e - k.back().t_s)});
    dir = direction(c.clamp);
  }
  if (t_end_s > k.back().t_s) k.push_back({t_end_s, k.back().position_m + dir * v * (t_end_s - k.back().t_s)});
  return k;
}

// ---------------------------------------------------------------- vertical dynamics

VerticalProblem::VerticalProblem(Rig rig, std::vector<CafeMotion> cafes, std::vector<DeflectionSample> samples,
                                 double dt_s, double t_end_s, bool fit_damping)
    : rig_(std::move(rig)), cafes_(std::move(cafes)), samples_(std::move(samples)), dt_s_(dt_s), t_end_s_(t_end_s),
      fit_damping_(fit_damping) {
  CAFES_REQUIRE(dt_s > 0 && t_end_s > 0, "dt " << dt_s << ", t_end " << t_end_s);
}

void VerticalProblem::bounds(double* lo, double* hi) const {
  lo[0] = 0.01 * rig_.cables.pretension_N, hi[0] = 100 * rig_.cables.pretension_N;
  if (fit_damping_) lo[1] = 0, hi[1] = 1e4;
}

std::vector<double> VerticalProblem::start() const {
  std::vector<double> p{rig_.cables.pretension_N};
  if (fit_damping_) p.push_back(rig_.damping_N_s_per_m);
  return p;
}

void VerticalProblem::residual(const double* p, double* r) const {
  Rig rig = rig_;
  rig.cables.pretension_N = p[0];
  if (fit_damping_) rig.damping_N_s_per_m = std::max(0.0, p[1]);
  DynamicsOptions opt;
  opt.abs_tol = 1e-10;
  opt.rel_tol = 1e-8;
  const DynamicsModel model = make_dynamics_model(rig, cafes_, opt);
  SimulationSettings s;
  s.t_end_s = t_end_s_;
  s.dt_s = dt_s_;
  const SimulationResult res = simulate(model, s);
  ++simulations_;
  const std::size_t n = cafes_.size();
  const std::size_t samples = res.t_s.size();
  for (std::size_t k = 0; k < samples_.size(); ++k) {
    const DeflectionSample& m = samples_[k];
    const double u = std::clamp(m.t_s / dt_s_, 0.0, static_cast<double>(samples - 1));
    const std::size_t a = std::min(static_cast<std::size_t>(u), samples - 1);
    const std::size_t b = std::min(a + 1, samples - 1);
    const double w = b > a ? (m.t_s - res.t_s[a]) / (res.t_s[b] - res.t_s[a]) : 0.0;
    const double z = res.z_m[a * n + m.cafe] + w * (res.z_m[b * n + m.cafe] - res.z_m[a * n + m.cafe]);
    r[k] = m.z_m - z;
  }
}

void VerticalProblem::jacobian(const double* p, double* J) const {
  const int n = parameters();
  const std::size_t m = samples_.size();
  std::vector<double> q(p, p + n), rp(m), rm(m);
  for (int j = 0; j < n; ++j) {
    // the damping's signal is the micrometre transients: a larger step keeps the
    // difference far above the integration error
    const double h = j == 0 ? 1e-3 * std::max(std::abs(p[j]), 1.0) : 5e-2 * std::max(std::abs(p[j]), 0.1);
    q[j] = p[j] + h;
    residual(q.data(), rp.data());
    q[j] = p[j] - h;
    residual(q.data(), rm.data());
    q[j] = p[j];
    for (std::size_t k = 0; k < m; ++k) J[k * n + j] = (rp[k] - rm[k]) / (2 * h);
  }
}

}  // namespace cafes::control
