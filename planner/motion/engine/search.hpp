#pragma once
/// The search over assignments and task orders (internal to the planner).
///
/// - start: a balanced contiguous zone partition (tasks by position, cut into
///   equal-workload runs, one per CAFE), sequenced along a sweep, both directions;
/// - QCSP-like problems: local search over assignments with the unidirectional
///   evaluator (exact longest path), restarts by perturbation, both sweep directions;
///   the best is realised by the trajectory evaluator in longest-path start order;
/// - every problem: large-neighbourhood search over (assignment, priority list) with
///   the trajectory evaluator (reassign, swap, reinsert, ruin-and-recreate of a
///   position window), restarts from the best;
/// - small problems: depth-first branch-and-bound over the serial schedule
///   (next task × its block) with bound pruning, exhaustive within its node budget.
///
/// Work is counted in evaluations, not seconds: budgets follow the problem size, so
/// the same input and seed give the same result on any machine; the time limit is
/// only a safety stop (it changes the result only when it cuts a budget short).
#include <cstdint>
#include <functional>

#include "cafes/planner/motion/engine/sgs.hpp"

namespace cafes::engine {

struct SearchOptions {
  std::uint64_t seed = 1;
  double time_limit_s = 2.0;
  double effort = 1.0;        ///< multiplies every work budget
  std::function<void(double best_s)> on_improve;  ///< called with each new best makespan
};

struct SearchResult {
  bool found = false;
  Solution solution;
  bool jit = true;
  Timetable timetable;        ///< evaluated with commands recorded
  long long evaluations = 0;
  bool budget_cut = false;    ///< the time limit stopped a budget early
};

SearchResult search(const Problem& problem, double lower_bound_s, const SearchOptions& options);

/// A task order for a fixed assignment by dispatching: the CAFE that is free first
/// takes, of its tasks whose predecessors are placed, the one that can start first.
std::vector<int> dispatch_order(const Problem& problem, const std::vector<int>& block);

/// The balanced contiguous zone partition with a sweep order (upward or downward).
Solution initial_solution(const Problem& problem, bool upward);

}  // namespace cafes::engine
