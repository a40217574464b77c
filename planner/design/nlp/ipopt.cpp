// Ipopt adapter for LineProblem: a TNLP with dense exact gradient and Jacobian.
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <cmath>

#include "cafes/planner/design/nlp/solvers.hpp"

namespace cafes::design {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class LineTnlp : public Ipopt::TNLP {
 public:
  LineTnlp(const LineProblem& p, NlpResult& out) : p_(p), out_(out) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = p_.n();
    m = p_.m();
    nnz_jac_g = n * m;
    nnz_h_lag = 0;  // limited-memory Hessian approximation
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    (void)n;
    p_.bounds(x_l, x_u);
    p_.upper(g_u);
    for (Index i = 0; i < m; ++i) g_l[i] = -2e19;  // Ipopt's "no lower bound"
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    const auto s = p_.start();
    for (Index i = 0; i < n; ++i) x[i] = s[i];
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    obj = p_.f(x);
    return std::isfinite(obj);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    p_.grad_f(x, grad);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    p_.g(x, g);
    return true;
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (Index i = 0; i < m; ++i) {
        for (Index j = 0; j < n; ++j) {
          iRow[i * n + j] = i;
          jCol[i * n + j] = j;
        }
      }
    } else {
      p_.jac_g(x, values);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L, const Number* z_U, Index m,
                         const Number* g, const Number* lambda, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.x.assign(x, x + n);
    out_.z_lower.assign(z_L, z_L + n);
    out_.z_upper.assign(z_U, z_U + n);
    out_.g.assign(g, g + m);
    out_.lambda.assign(lambda, lambda + m);
    out_.f = obj;
  }

 private:
  const LineProblem& p_;
  NlpResult& out_;
};

const char* status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "Unknown_Status";
}

}  // namespace

NlpResult solve_with_ipopt(const LineProblem& problem) {
  NlpResult out;
  // One application per thread, reused: registering Ipopt's options costs far more
  // than solving these small problems. Every solve sets the same options, so results
  // do not depend on what was solved before.
  thread_local Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  thread_local Ipopt::ApplicationReturnStatus init_status = Ipopt::Internal_Error;
  if (!Ipopt::IsValid(app)) {
    app = IpoptApplicationFactory();
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetStringValue("hessian_approximation", "limited-memory");
    app->Options()->SetNumericValue("tol", 1e-10);
    app->Options()->SetIntegerValue("max_iter", 500);
    app->Options()->SetStringValue("mu_strategy", "adaptive");
    init_status = app->Initialize("");
  }
  Ipopt::ApplicationReturnStatus status = init_status;
  if (status != Ipopt::Solve_Succeeded) {
    out.status = status_name(status);
    out.status_code = static_cast<int>(status);
    return out;
  }
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new LineTnlp(problem, out);
  status = app->OptimizeTNLP(nlp);
  out.status = status_name(status);
  out.status_code = static_cast<int>(status);
  out.ok = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  out.infeasible = status == Ipopt::Infeasible_Problem_Detected;
  if (auto stats = app->Statistics(); Ipopt::IsValid(stats)) out.iterations = stats->IterationCount();
  return out;
}

}  // namespace cafes::design
