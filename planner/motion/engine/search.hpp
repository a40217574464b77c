#pragma once
/// The search over assignments and task orders (internal to the planner).
///
/// - start: the warm start (if any), then a balanced contiguous zone partition (tasks by
///   position, cut into equal-workload runs, one per CAFE), sequenced along a sweep, both
///   directions, and by dispatching;
/// - QCSP-like problems: local search over assignments with the unidirectional
///   evaluator (exact longest path), restarts by perturbation, both sweep directions;
///   in a portfolio's later searches, later runs over assignments and passes with the
///   two-pass evaluator (bidirectional schedules: every CAFE sweeps one way, then back), from
///   the best so far;
///   the best is realised by the trajectory evaluator in longest-path start order;
/// - QCSP-like problems of up to 40 tasks: then the exact mode (engine/exact.*), which proves the
///   best optimal or improves on it;
/// - other problems: boundary tasks handed from the CAFEs finishing last to their neighbours;
///   with fewer than about 10 evaluations per task in the budget (large problems) the finish
///   times are evened out along the line (diffuse, in search.cpp) before and after that, with
///   restarts, for most of the budget (and the downward start gives crews the nearer side);
/// - every problem: large-neighbourhood search over (assignment, priority list) with
///   the trajectory evaluator (reassign, swap, reinsert, exchange, the or-opt of a CAFE's
///   route, ejection chains along the line), restarts from the best;
/// - small problems: depth-first branch-and-bound over the serial schedule
///   (next task × its block) with bound pruning.
///
/// Anytime: the phases are scheduled by the Budget's fraction (time, or work in the
/// deterministic mode) and the last one runs until the budget stops it.
#include <cstdint>
#include <functional>
#include <optional>

#include "cafes/planner/motion/engine/budget.hpp"
#include "cafes/planner/motion/engine/sgs.hpp"

namespace cafes::engine {

struct SearchOptions {
  std::uint64_t seed = 1;
  std::function<void(double best_s)> on_improve;  ///< called with each new best makespan
  std::vector<Solution> warm_starts;              ///< evaluated first (must be valid: eligible blocks)
  /// Runs the exact phases (the serial-schedule tree of small problems, the exact mode of
  /// QCSP-like ones); off in the other searches of a portfolio, which would repeat them.
  bool exact = true;
  /// QCSP-like problems: after its first unidirectional run in each direction, the runs search
  /// two-pass schedules (engine/two_pass.hpp) from the best so far; off in the first search of a
  /// portfolio (and in a single search), which stays unidirectional.
  bool two_pass = false;
};

struct SearchResult {
  bool found = false;
  Solution solution;
  bool jit = true;
  Timetable timetable;        ///< evaluated with commands recorded
  long long evaluations = 0;
  double lower_bound_s = 0;   ///< the bound it was given, or what the exact mode proved (the larger)
};

/// Work units of one evaluation of `problem` (for Budget::count), about its cost.
double evaluation_work(const Problem& problem);

SearchResult search(const Problem& problem, double lower_bound_s, const SearchOptions& options, Budget& budget);

/// What dispatching works on: per CAFE when it is free and where it stands, per task whether it
/// is placed and when it ends (times s, positions m). Starts at the CAFEs' ready times and
/// start positions.
class DispatchState {
 public:
  DispatchState(const Problem& problem, const std::vector<int>& block);
  /// The earliest start of task j after what is placed: its release, its predecessors' ends and
  /// each member's travel from where it stands; ∞ while a predecessor is not placed (or, with
  /// `placed_preds_only`, after the placed ones).
  double start_of(int j, bool placed_preds_only = false) const;
  /// Places task j at `start_s`: its members are free at its end, where it leaves them.
  void place(int j, double start_s);
  /// Counts task j as placed without placing it (it constrains nothing).
  void skip(int j) { done_[j] = 1; }
  bool placed(int j) const { return done_[j] != 0; }
  double free_at(int c) const { return t_[c]; }
  double at_m(int c) const { return x_[c]; }

 private:
  const Problem& p_;
  const std::vector<int>& block_;
  std::vector<double> t_, x_, end_;
  std::vector<char> done_;
};

/// A task order for a fixed assignment by dispatching: the CAFE that is free first
/// takes, of its tasks whose predecessors are placed, the one that can start first (ties: the
/// lowest index), searched outwards from where it stands, so that a step costs about the tasks
/// within reach rather than all of the CAFE's. Polls `stop` (if set) every few dozen tasks and
/// returns an empty order when it says stop.
std::vector<int> dispatch_order(const Problem& problem, const std::vector<int>& block,
                                const std::function<bool()>& stop = {});

/// The order in which dispatching would place the tasks if every CAFE c took them in the order
/// `seq[c]` (task indices; those c is no member of under `block` are passed over): the CAFE free
/// first places its next task once every member whose sequence holds it has it next and the
/// predecessors that some sequence holds are placed; when every CAFE waits, the waiting task of
/// the CAFE free first goes anyway. Tasks no member's sequence holds are left out. An order made
/// by dispatching comes back as it was, from its per-CAFE sequences.
std::vector<int> replay_order(const Problem& problem, const std::vector<int>& block,
                              const std::vector<std::vector<int>>& seq);

/// The balanced contiguous zone partition with a sweep order (upward or downward). A crew
/// task goes to the block around the CAFE whose share it falls in, or, with `crews_by_side`,
/// to the one on the side of that share it lies on.
Solution initial_solution(const Problem& problem, bool upward, bool crews_by_side = false);

}  // namespace cafes::engine
