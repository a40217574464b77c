#pragma once
/// The two-pass evaluator for QCSP-like problems (as engine/uds.hpp): bidirectional schedules
/// in which every CAFE sweeps at most twice — first one way, then back — and all CAFEs make the
/// same two passes. Given which CAFE does each task and in which pass (0 or 1), and the first
/// pass's direction, each CAFE does its pass-0 tasks in position order along the first pass,
/// then its pass-1 tasks along the second; the earliest start times are the longest paths in
/// the DAG of
///   - CAFE sequence arcs (end of the previous task + travel),
///   - precedence arcs (`after`),
///   - interference arcs: when task i (on CAFE v) and task j (on w > v) stand closer than v and w
///     must stay apart, the one in the earlier pass goes first; within one pass, the one ahead in
///     that pass's sweep; the other waits for it to end, plus the missing distance over the speed;
/// with ready time + engage delay + travel from the start for each CAFE's first task and release
/// times. With every task in pass 0 this is the unidirectional schedule of the first direction.
/// A cycle means the assignment has no such schedule. The schedule is a relaxation of the
/// trajectories (as the unidirectional one): the caller realises it with the timetable evaluator.
///
/// Cost of an evaluation, m jobs: O(m²) (every pair of tasks on different CAFEs is compared).
#include <vector>

#include "cafes/planner/motion/engine/uds.hpp"

namespace cafes::engine {

class TwoPass : private SweepLine {
 public:
  explicit TwoPass(const Problem& problem);
  /// Makespan (+inf when cyclic). `cafe`, `pass`: size n_jobs; `first_up`: the first pass runs
  /// upward. `start` (if given) receives each job's start time, s; `sum_end` the sum of the
  /// CAFEs' last task ends, s (a tie-break for the search).
  double evaluate(const std::vector<int>& cafe, const std::vector<char>& pass, bool first_up,
                  std::vector<double>* start = nullptr, double* sum_end = nullptr);
  using SweepLine::unscheduled;

 private:
  // scratch
  std::vector<int> indeg_, queue_, arc_off_, arc_to_, arc_n_;
  std::vector<double> arc_lag_;
  struct Arc {
    int from, to;
    double lag;
  };
  std::vector<Arc> arcs_;
};

}  // namespace cafes::engine
