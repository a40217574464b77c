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
///
/// Cost of an evaluation, m jobs on n CAFEs: O(n·m), with no sorting (the jobs are put in sweep
/// order once) and no graph stored. A job's in-arcs — its sequence predecessor, at most one per
/// other CAFE, its `after` tasks — are found by merging the CAFEs' sequences. Sequence and
/// interference arcs all go up the key x − D(0, c) upward and down it downward (x the job's
/// position, D(0, c) the distance its CAFE c keeps from CAFE 0), so the jobs taken in that order, merged from the
/// sequences, are a topological order unless an `after` arc goes against it; only then are the arcs
/// stored and the longest paths found by a depth-first search along them (which finds the cycles).
#include <vector>

#include "cafes/planner/motion/engine/problem.hpp"

namespace cafes::engine {

/// What the sweep evaluators (Uds, engine/two_pass.hpp's TwoPass) share: the centre distances the
/// CAFEs keep, each job's position and duration, the jobs in sweep order, and the start and the
/// end of an evaluation.
class SweepLine {
 public:
  /// After an infeasible evaluation: how many jobs the cycle(s) left unscheduled (1 when a job
  /// misses its due time).
  int unscheduled() const { return unscheduled_; }

 protected:
  explicit SweepLine(const Problem& problem);
  /// est_ from the release and ready times and, for each CAFE's first job in seq_, the engage
  /// delay and travel from its start.
  void initial_starts(const std::vector<int>& cafe);
  /// The evaluation's answer once est_ and end_ hold the longest paths and unscheduled_ counts
  /// the jobs left on or after a cycle: +inf when there are any or a job ends after its due time;
  /// otherwise `mk`, with `start` (the jobs' start times, s) and `sum_end` (the sum of the CAFEs'
  /// last task ends, s) filled when given.
  double finish(double mk, std::vector<double>* start, double* sum_end);

  const Problem& p_;
  std::vector<std::vector<double>> dist_;   // dist_[v][w]: required centre distance of CAFEs v < w, m
  std::vector<double> pos_, dur_;           // per job: position m, duration s
  std::vector<int> up_order_, down_order_;  // the jobs by position ascending / descending, ties by topological rank
  // scratch of an evaluation
  int unscheduled_ = 0;
  std::vector<std::vector<int>> seq_;  // per CAFE: its jobs in the order it does them
  std::vector<double> est_, end_;      // per job: earliest start, end, s
};

class Uds : private SweepLine {
 public:
  explicit Uds(const Problem& problem);
  /// Makespan (+inf when cyclic). `start` (if given) receives each job's start time;
  /// `sum_end` the sum of the CAFEs' last task ends (a tie-break for the search).
  double evaluate(const std::vector<int>& cafe, bool upward, std::vector<double>* start = nullptr,
                  double* sum_end = nullptr);
  using SweepLine::unscheduled;
  /// True when job j and a task it is `after` or that is `after` it stand at one position on
  /// CAFEs apart with the one to go first behind in the sweep (upward on the lower CAFE,
  /// downward on the higher one): the interference arc between them closes a cycle, so the
  /// assignment has no unidirectional schedule. O(such tasks); with every `after` pair at one
  /// position (as in QCSP), an assignment is cyclic exactly when this holds for some job.
  bool crosses_after(const std::vector<int>& cafe, bool upward, int j) const;

 private:
  std::vector<int> in_off_;                 // job j's in-arcs are in_src_/in_lag_[in_off_[j] ...]
  std::vector<std::vector<int>> same_pos_;  // per job: the tasks at its position it is after (≥ 0) or before (~k)
  // scratch
  std::vector<std::vector<double>> spos_;
  std::vector<int> in_src_, in_n_, state_, cursor_, stack_, next_, ptr_;
  std::vector<double> in_lag_;
  /// Calls f(source, lag) for each in-arc of job seq_[c][k] (its sequence predecessor, its
  /// interference sources, its `after` tasks) until f returns false (then false). The interference
  /// sources come from merging the sequences (ptr_): after reset_merges(), each CAFE's jobs must be
  /// visited in sequence order.
  template <class F>
  bool in_arcs(int c, int k, bool upward, F&& f);
  void reset_merges(bool upward);
  /// The longest paths in key order with the arcs found on the way; false (nothing decided) when
  /// a job's in-arc comes from a job later in that order.
  bool sweep(bool upward, double* mk);
  /// The same by depth-first search over the stored arcs; counts unscheduled_.
  double search_arcs(bool upward);
  void add_arc(int from, int to, double lag) {
    in_src_[in_off_[to] + in_n_[to]] = from;
    in_lag_[in_off_[to] + in_n_[to]++] = lag;
  }
};

}  // namespace cafes::engine
