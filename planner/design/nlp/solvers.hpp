#pragma once
/// The two solvers behind `cafes design`, each in its own translation unit so the
/// heavy headers stay there: Ipopt for the continuous line design (nlp/ipopt.cpp)
/// and NLopt for the derivative-free worst-case CAFE placement (nlp/nlopt.cpp).
#include <functional>
#include <string>
#include <vector>

#include "cafes/planner/design/nlp/model.hpp"

namespace cafes::design {

/// What Ipopt returned for one LineProblem.
struct NlpResult {
  bool ok = false;               ///< Solve_Succeeded or Solved_To_Acceptable_Level
  bool infeasible = false;       ///< Ipopt proved (locally) that no point meets the constraints
  std::string status;            ///< Ipopt's ApplicationReturnStatus name, e.g. "Solve_Succeeded"
  int status_code = 0;           ///< its numeric value
  int iterations = 0;
  double f = 0;                  ///< objective at x (cost units)
  std::vector<double> x;         ///< solution (LineProblem variables)
  std::vector<double> g;         ///< constraint values at x (SI)
  /// Ipopt's constraint multipliers. Ipopt's convention: L = f + Σ λ_i g_i, so at an
  /// active upper limit λ_i ≥ 0 and d(optimal cost)/d(limit_i) = −λ_i.
  std::vector<double> lambda;
  std::vector<double> z_lower, z_upper;  ///< bound multipliers (≥ 0)
};

/// Solves min f s.t. g ≤ upper, bounds, with exact gradients and Jacobian
/// (Hessian by Ipopt's limited-memory quasi-Newton update). Deterministic.
NlpResult solve_with_ipopt(const LineProblem& problem);

/// Result of the derivative-free search for the placement that sags most.
struct PlacementSearch {
  std::vector<double> positions_m;  ///< CAFE centres, increasing, m from the left anchor
  double sag_m = 0;                 ///< objective at positions_m (the largest sag anywhere), m
  int evaluations = 0;              ///< objective evaluations over all starts
  std::string result;               ///< NLopt's result code of the best start, e.g. "XTOL_REACHED"
};

/// Maximises `sag(positions)` over ordered CAFE centres in [lo_m, hi_m] with
/// neighbours at least `pitch_m` apart, by NLopt's COBYLA (derivative-free, with the
/// ordering constraints) from each start (each a feasible placement). Variables are the
/// first position and the n − 1 gaps.
PlacementSearch search_worst_placement(const std::function<double(const std::vector<double>&)>& sag,
                                       double lo_m, double hi_m, double pitch_m,
                                       const std::vector<std::vector<double>>& starts, int max_evaluations);

}  // namespace cafes::design
