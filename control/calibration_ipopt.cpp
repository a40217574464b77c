// Ipopt adapter for the least-squares problems of `cafes calibrate`: f = ½‖r‖², exact
// gradient Jᵀr, Gauss–Newton Hessian JᵀJ (dense lower triangle), bounds only.
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cmath>

#include "cafes/control/calibration_problem.hpp"
#include "cafes/core/error.hpp"

namespace cafes::control {

namespace {

using Ipopt::Index;
using Ipopt::Number;

/// Caches r and J at the last point asked for (Ipopt asks f, ∇f and the Hessian at the
/// same x; the vertical problem's Jacobian costs 2n simulations).
class LeastSquaresTnlp : public Ipopt::TNLP {
 public:
  LeastSquaresTnlp(const LeastSquaresProblem& p, LeastSquaresResult& out)
      : p_(p), out_(out), n_(p.parameters()), m_(p.residuals()), r_(m_), J_(static_cast<std::size_t>(m_) * n_) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = n_;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = n_ * (n_ + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number*, Number*) override {
    p_.bounds(x_l, x_u);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    const auto s = p_.start();
    for (Index i = 0; i < n; ++i) x[i] = s[i];
    return true;
  }
  /// The objective scaled by 1/f(start) and every parameter by √(H_jj/f(start)), H = JᵀJ at
  /// the start, so that the scaled problem has a unit Hessian diagonal whatever the units
  /// (a pretension in N, a damping whose signal is micrometres).
  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n, Number* x_scaling, bool& use_g_scaling,
                              Index, Number*) override {
    const auto s = p_.start();
    jacobian_at(s.data(), true);
    double f0 = 0;
    for (double v : r_) f0 += 0.5 * v * v;
    f0 = std::max(f0, 1e-300);
    obj_scaling = 1 / f0;
    use_x_scaling = true;
    for (Index j = 0; j < n; ++j) {
      double h = 0;
      for (int k = 0; k < m_; ++k) h += J_[static_cast<std::size_t>(k) * n_ + j] * J_[static_cast<std::size_t>(k) * n_ + j];
      x_scaling[j] = h > 0 ? std::sqrt(h / f0) : 1.0;
    }
    use_g_scaling = false;
    have_r_ = have_J_ = false;
    return true;
  }
  bool eval_f(Index, const Number* x, bool new_x, Number& obj) override {
    residuals_at(x, new_x);
    obj = 0;
    for (double v : r_) obj += 0.5 * v * v;
    return std::isfinite(obj);
  }
  bool eval_grad_f(Index, const Number* x, bool new_x, Number* grad) override {
    jacobian_at(x, new_x);
    for (int j = 0; j < n_; ++j) grad[j] = 0;
    for (int k = 0; k < m_; ++k) {
      for (int j = 0; j < n_; ++j) grad[j] += J_[static_cast<std::size_t>(k) * n_ + j] * r_[k];
    }
    return true;
  }
  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override { return true; }
  bool eval_h(Index, const Number* x, bool new_x, Number obj_factor, Index, const Number*, bool, Index, Index* iRow,
              Index* jCol, Number* values) override {
    if (values == nullptr) {
      Index k = 0;
      for (int a = 0; a < n_; ++a) {
        for (int b = 0; b <= a; ++b) iRow[k] = a, jCol[k] = b, ++k;
      }
      return true;
    }
    jacobian_at(x, new_x);
    Index k = 0;
    for (int a = 0; a < n_; ++a) {
      for (int b = 0; b <= a; ++b) {
        double s = 0;
        for (int i = 0; i < m_; ++i) s += J_[static_cast<std::size_t>(i) * n_ + a] * J_[static_cast<std::size_t>(i) * n_ + b];
        values[k++] = obj_factor * s;
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.p.assign(x, x + n);
    out_.cost = obj;
  }

 private:
  void residuals_at(const Number* x, bool new_x) {
    if (new_x || !have_r_) {
      p_.residual(x, r_.data());
      have_r_ = true;
      have_J_ = false;
    }
  }
  void jacobian_at(const Number* x, bool new_x) {
    residuals_at(x, new_x);
    if (!have_J_) {
      p_.jacobian(x, J_.data());
      have_J_ = true;
    }
  }
  const LeastSquaresProblem& p_;
  LeastSquaresResult& out_;
  int n_, m_;
  std::vector<double> r_, J_;
  bool have_r_ = false, have_J_ = false;
};

const char* status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    default: return "Ipopt_Error";
  }
}

}  // namespace

LeastSquaresResult solve_least_squares(const LeastSquaresProblem& problem) {
  LeastSquaresResult out;
  const int n = problem.parameters(), m = problem.residuals();
  CAFES_REQUIRE(n > 0 && m > n, m << " residuals for " << n << " parameters");
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  // Tolerances of the scaled problem (unit Hessian diagonal, f = 1 at the start). A fit
  // whose Jacobian is by differences of simulations cannot drive its gradient below their
  // error (10⁻³ scaled): it stops as "acceptable" once f no longer changes (10⁻¹⁰ relative)
  // for three iterations, a small fraction of a standard error from the optimum.
  app->Options()->SetNumericValue("tol", 1e-8);
  app->Options()->SetNumericValue("acceptable_tol", 1e-2);
  app->Options()->SetNumericValue("acceptable_obj_change_tol", 1e-10);
  app->Options()->SetIntegerValue("acceptable_iter", 3);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetStringValue("nlp_scaling_method", "user-scaling");
  app->Options()->SetIntegerValue("max_iter", 60);
  Ipopt::ApplicationReturnStatus status = app->Initialize("");
  if (status == Ipopt::Solve_Succeeded) {
    Ipopt::SmartPtr<Ipopt::TNLP> nlp = new LeastSquaresTnlp(problem, out);
    status = app->OptimizeTNLP(nlp);
  }
  out.status = status_name(status);
  out.ok = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  if (auto stats = app->Statistics(); Ipopt::IsValid(stats)) out.iterations = stats->IterationCount();
  if (out.p.empty()) out.p = problem.start();
  std::vector<double> r(m), J(static_cast<std::size_t>(m) * n);
  problem.residual(out.p.data(), r.data());
  problem.jacobian(out.p.data(), J.data());
  out.covariance = least_squares_covariance(J, r, n);
  double rr = 0;
  for (double v : r) rr += v * v;
  out.cost = 0.5 * rr;
  out.sigma = std::sqrt(rr / (m - n));
  out.std_error.resize(n);
  for (int j = 0; j < n; ++j) out.std_error[j] = std::sqrt(out.covariance[j * n + j]);
  return out;
}

}  // namespace cafes::control
