#pragma once
/// The planner's compiled form of a Scenario: CAFE gaps and reachable ranges,
/// each task's member slots and the CAFE blocks that may do it, and the lower
/// bounds. Internal to the planner (plan.cpp and the engine_* files).
///
/// Units: positions m (CAFE centres along the cable), times s, speed m/s.
#include <algorithm>
#include <string>
#include <vector>

#include "cafes/planner/motion/scenario.hpp"

namespace cafes::engine {

/// One task as the engine sees it. A task is done by a block of `crew` neighbouring
/// CAFEs b, b+1, …, b+crew−1 (b = the block's leftmost CAFE).
struct Job {
  TaskKind kind = TaskKind::visit;
  int crew = 1;
  std::vector<double> slot_m;      ///< member i's position at the (pick / mirror start), size crew
  std::vector<double> slot_to_m;   ///< carry: member i's position at the place; mirror: at the end
  double duration_s = 0;           ///< visit / pick dwell
  double place_duration_s = 0;     ///< carry place dwell
  double move_m = 0;               ///< carry / mirror: distance each member moves (≥ 0)
  double release_s = 0;
  double due_s = 1e300;            ///< +huge when none
  std::vector<int> preds;          ///< task indices that must end before this starts
  std::vector<int> succs;
  std::vector<int> blocks;         ///< eligible leftmost CAFE indices, ascending

  /// True when the block with leftmost CAFE `b` may do it.
  bool allows(int b) const { return std::binary_search(blocks.begin(), blocks.end(), b); }
};

struct Problem {
  int n_cafes = 0;
  int n_jobs = 0;
  double speed_mps = 1;
  double switch_time_s = 0;
  double engage_delay_s = 0;
  int max_clamped = 0;             ///< 0 = unlimited
  double stagger_s = 0;
  std::vector<double> x0_m;        ///< start positions, ascending
  std::vector<double> ready_s;
  std::vector<double> gap_m;       ///< gap_m[c]: min centre distance of CAFE c and c+1 (size n−1)
  std::vector<double> lo_m, hi_m;  ///< where CAFE c's centre can ever be (zone ∩ travel ∩ room for the others)
  std::vector<Job> jobs;
  std::vector<int> topo;           ///< a topological order of the jobs by `preds`

  /// Min time for CAFE c to get from x to y starting at rest (travel plus the
  /// short-move manoeuvre when the distance is under v·switch_time), excluding the delay.
  double travel_s(double dist_m) const;
  /// True when visit-only, crew 1, switch time 0, no capacity limit, no stagger:
  /// the unidirectional longest-path evaluator applies exactly.
  bool qcsp_like() const;
  /// How long the crew of `job` is busy once together (dwell + move + dwell), s.
  double processing_s(const Job& job) const;
};

struct CompileResult {
  Problem problem;
  bool infeasible = false;
  std::string reason;  ///< names the task and the constraint
};

/// Compiles `scenario` with `stagger_s`. Detects structural infeasibility (a task
/// no block of CAFEs can reach, a crew larger than the CAFEs, cyclic `after`).
CompileResult compile(const Scenario& scenario, double stagger_s);

struct Bounds {
  double lower_bound_s = 0;
  std::vector<double> head_s;   ///< per job: earliest possible start
  std::vector<double> tail_s;   ///< per job: processing of the longest successor chain after it
  int violated_due = -1;        ///< a job whose due time is below its earliest end (−1 = none)
};

/// Lower bounds: per-job reach (ready + travel from the nearest eligible block +
/// processing), precedence chains (heads and tails; travel between two linked tasks that
/// only the same CAFE can do), workload per CAFE interval
/// (tasks that only CAFEs a..b can do, shared by those of them that work, from their ready
/// times: shared_finish_s).
Bounds lower_bounds(const Problem& p);

/// The least makespan at which CAFEs free from `free_s` on (one entry per CAFE, any order; sorted
/// here) can have done `work_s` of member-time between them. A CAFE that does nothing need not
/// become free, so it is min over s ≥ 1 of (work + the s earliest free times) / s.
double shared_finish_s(std::vector<double>& free_s, double work_s);

}  // namespace cafes::engine
