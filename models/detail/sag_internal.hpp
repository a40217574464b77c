#pragma once
/// Internals shared by the static sag solvers (models/sag*.cpp). Not a public API.
#include <cmath>
#include <cstddef>
#include <vector>

#include "cafes/models/rig.hpp"
#include "cafes/models/sag.hpp"

namespace cafes::sag_detail {

/// A node of the line: anchor, support or (merged) load.
struct Node {
  double x_m;       ///< straight-state position along the chord, m
  double weight_N;  ///< total weight of the loads at this node, N (vertical)
  bool pinned;      ///< anchor or support
};

/// The line's nodes, left to right, and where each load went.
struct Line {
  std::vector<Node> nodes;
  std::vector<std::size_t> load_node;    ///< node index of each input load (input order)
  std::vector<std::size_t> pinned;       ///< indices of pinned nodes, left to right (anchors + supports)
};

/// Validates the loads (CAFES_REQUIRE) and builds the node list.
Line build_line(const Rig& rig, const std::vector<PointLoad>& loads);

/// Sizes the result vectors for `line` and fills positions and per-load sags
/// (after node_sag_m is set use finish()).
void prepare(SagResult& result, const Line& line);
/// Fills sag_m from node_sag_m, max tension, anchor_load_total_N, and a default max sag
/// (the largest node sag) unless the solver already set a larger one.
void finish(SagResult& result, const Line& line);

/// Bending moment (N·m) of a simply supported span [x0, x1] at the nodes
/// first..last (inclusive, sorted, inside the span) carrying the node loads `w` (N,
/// down +) and a uniform load q (N/m): out[i − first].
void span_moments(const std::vector<double>& x, const std::vector<double>& w, std::size_t first, std::size_t last,
                  double q_N_per_m, std::vector<double>& out);

/// Outcome of newton().
struct NewtonResult {
  int iterations = 0;
  bool converged = false;
  double residual_N = 0;  ///< largest node force imbalance at the end, N
};

/// Newton's method with the energy line search, shared by the sag models. The model keeps
/// a current and a trial state; the callables act on them:
///   imbalance(trial, jacobian) -> N   largest node force imbalance of the current (or trial)
///                                     state; with `jacobian`, also assembles the stiffness there
///   solve() -> m                      the Newton step from the last stiffness; its largest component
///   try_step(alpha)                   trial = current + alpha * step
///   energy(trial) -> J                potential energy of the current (or trial) state
///   accept()                          current = trial
/// The line search halves alpha from 1 (at most 40 times) until the trial lowers the
/// energy or — near the solution, where energy differences drown in rounding — the force
/// imbalance. Converged when the imbalance is at most `force_tol_N`; a step below
/// 1e-14 · `length_m` stops the iteration (converged if within 1000 · tolerance). The
/// energy of the current state is computed once: after accept() it is the last trial's.
template <class Imbalance, class Solve, class TryStep, class Energy, class Accept>
NewtonResult newton(Imbalance&& imbalance, Solve&& solve, TryStep&& try_step, Energy&& energy, Accept&& accept,
                    double force_tol_N, double length_m, int max_iterations = 100) {
  NewtonResult r;
  r.residual_N = imbalance(false, true);
  r.converged = r.residual_N <= force_tol_N;
  double e_current = 0;  // energy of the current state, once known: the last trial's, accepted
  for (; r.iterations < max_iterations && !r.converged; ++r.iterations) {
    const double max_step = solve();
    const double e0 = r.iterations == 0 ? energy(false) : e_current;
    double alpha = 1.0;
    for (int ls = 0; ls < 40; ++ls, alpha *= 0.5) {
      try_step(alpha);
      e_current = energy(true);
      if (e_current <= e0 + 1e-14 * std::abs(e0)) break;
      if (imbalance(true, false) < r.residual_N) break;
    }
    accept();
    r.residual_N = imbalance(false, true);
    if (r.residual_N <= force_tol_N) {
      r.converged = true;
    } else if (alpha * max_step <= 1e-14 * length_m) {  // stalled at rounding level
      r.converged = r.residual_N <= force_tol_N * 1e3;
      ++r.iterations;
      break;
    }
  }
  return r;
}

}  // namespace cafes::sag_detail
