#pragma once
/// Exact mode for QCSP-like problems (visit tasks of one CAFE each, no switch time, unlimited
/// drive, no stagger): a branch-and-bound that proves optimality over every schedule the rules
/// allow, bidirectional ones included (internal to the planner).
///
/// The model. For such a problem a set of task intervals [S_j, S_j + p_j] on given CAFEs can be
/// realised by trajectories if and only if these pairwise conditions hold:
/// - two tasks of one CAFE are apart in time by at least the travel between them, |x_a − x_b|/v;
/// - task a of CAFE i and task b of CAFE k > i with x_b − x_a < D_ik (the sum of the gaps between
///   them) do not overlap and are apart by (D_ik − (x_b − x_a))/v, in whichever order;
/// - every task starts late enough for each CAFE to have made room from its start position after
///   its ready time and engage delay (its own travel included), and not before its release or its
///   CAFE's ready time.
/// Necessity is clear; sufficiency: CAFE k following the largest of x_a + D_ik − v·dist(t, [S_a,
/// E_a]) over the tasks a of CAFEs i ≤ k, its start held until it may move (x0_i + D_ik − v·(t −
/// ready_i − delay)⁺) and lo_k is a trajectory of speed v or 0 that keeps every gap and stands at
/// each of its tasks while they last — exactly what the conditions say.
///
/// The search places tasks in the order of their start times (non-decreasing): each child puts
/// one task whose predecessors are placed on one of its CAFEs at the earliest time the
/// conditions allow against the tasks placed so far (with monotone starts only each CAFE's last
/// task matters). Every schedule is dominated by the one its start order produces, so the tree
/// holds an optimum. Pruning: the partial makespan, each open task's earliest end plus its
/// precedence tail, and the workload over the CAFEs from when each is free. When all data are
/// integral (durations, releases, ready times, delay, positions and gaps over the speed), every
/// start time of the earliest schedule of a fixed structure is a longest path of integral lags,
/// so the optimum is integral and a node is pruned unless it can beat the incumbent by a whole
/// unit.
#include <functional>
#include <vector>

#include "cafes/planner/motion/engine/problem.hpp"

namespace cafes::engine {

/// True when the exact model above describes the problem's rules.
bool exact_applies(const Problem& p);

/// The grid every optimum of an exact_applies() problem lies on: 1 when all its data are
/// integral in s (positions and gaps divided by the speed), 0 when no grid is known.
double optimum_grid_s(const Problem& p);

struct ExactResult {
  bool complete = false;       ///< the whole tree was searched
  double lower_bound_s = 0;    ///< valid for every schedule; the optimum when complete
  bool found = false;          ///< a schedule better than the incumbent was found (below)
  double makespan_s = 0;
  std::vector<int> cafe;       ///< per job
  std::vector<double> start_s; ///< per job
  long long nodes = 0;
};

/// Branch-and-bound against `incumbent_s` (the makespan of a known schedule, +inf if none) with
/// `lower_bound_s` valid for the problem and `base` = lower_bounds(p) (precedence tails). Polls
/// `stop` every few hundred nodes (each call with the nodes done since the last) and gives up
/// when it returns true (complete = false). Memory O(m²·n) for m tasks and n CAFEs (meant for
/// small problems).
ExactResult exact_search(const Problem& p, const Bounds& base, double incumbent_s, double lower_bound_s,
                         const std::function<bool(long long nodes)>& stop);

}  // namespace cafes::engine
