#pragma once
/// The unidirectional-schedule evaluator (Bierwirth & Meisel 2009) for QCSP-like
/// problems (visit tasks of one CAFE each, no switch time, no drive limit): given
/// which CAFE does each task and one sweep direction, every CAFE does its tasks in
/// position order along the sweep, and the earliest start times are the longest
/// paths in a DAG of
///   - CAFE sequence arcs (end of the previous task + travel),
///   - precedence arcs (`after`),
///   - interference arcs: CAFEs v < w must stay Σ gap(v..w−1) apart; when task i
///     (on v) and task j (on w) stand closer than that, the one behind in the sweep
///     waits for the one ahead, plus the missing distance over the speed;
/// with ready time + engage delay + travel from the start for each CAFE's first task
/// and release times. A cycle means the assignment has no unidirectional schedule.
#include <vector>

#include "cafes/planner/motion/engine/problem.hpp"

namespace cafes::engine {

class Uds {
 public:
  explicit Uds(const Problem& problem);
  /// Makespan (+inf when cyclic). `start` (if given) receives each job's start time;
  /// `sum_end` the sum of the CAFEs' last task ends (a tie-break for the search).
  double evaluate(const std::vector<int>& cafe, bool upward, std::vector<double>* start = nullptr,
                  double* sum_end = nullptr);
  /// After an infeasible evaluate: how many jobs the cycle(s) left unscheduled.
  int unscheduled() const { return unscheduled_; }

 private:
  const Problem& p_;
  int unscheduled_ = 0;
  std::vector<std::vector<double>> dist_;  // dist_[v][w]: required centre distance of CAFEs v < w
  std::vector<double> pos_, dur_;
  std::vector<int> rank_;                  // topological rank (ties within a position)
  // scratch
  std::vector<std::vector<int>> seq_;
  std::vector<std::vector<double>> spos_;
  std::vector<int> head_, next_, to_, indeg_, queue_;
  std::vector<double> lag_, est_, end_;
  void add_arc(int from, int to, double lag);
};

}  // namespace cafes::engine
