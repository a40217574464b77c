#pragma once
/// The general timetable evaluator: a serial schedule-generation scheme over CAFE
/// trajectories. Given who does each task (a block of CAFEs) and a priority list,
/// it schedules the tasks one by one (precedence-consistent), each as early as
/// possible against everything already committed:
///
/// - every CAFE has a committed piecewise-linear trajectory and then stands still
///   ("parked") forever; all committed trajectories are pairwise conflict-free at
///   all times (the invariant);
/// - a move is one constant-speed leg (go, stop). Its earliest departure against the
///   neighbour ahead is closed-form: with u(t) the free room ahead, the departure must
///   satisfy t_dep ≥ sup{t − u(t)/v : u(t) < distance}. This equals the arrival of the
///   chase-and-follow trajectory, so single legs lose nothing;
/// - a parked neighbour in the way is pushed (its own move, recursively, as early as
///   it may);
/// - clamp rules: go/stop commands are issued engage_delay before their effect, at
///   least switch_time apart, never before ready; a displacement shorter than
///   v·switch_time is done as an overshoot-and-back manoeuvre;
/// - drive capacity (CAFEs on the moving strands) and the clamp-on stagger delay a
///   departure until a slot is free; when the drive is busy, a CAFE first creeps as
///   far as the drive and its neighbour allow, then goes on when a slot frees up;
/// - cooperative visits: members move to their slots, the dwell starts when all are
///   there; carry: pick, one group move with identical command instants, place;
///   mirror: pre-position, then one symmetric move on opposite strands.
#include <cstdint>
#include <vector>

#include "cafes/models/kinematics.hpp"
#include "cafes/planner/motion/engine/problem.hpp"

namespace cafes::engine {

struct Solution {
  std::vector<int> block;  ///< per job: leftmost CAFE of its crew
  std::vector<int> order;  ///< priority list (a permutation of the jobs)
};

struct JobTime {
  double start_s = 0, end_s = 0, pick_end_s = 0, place_start_s = 0;
};

struct Timetable {
  bool ok = false;            ///< false: the policy found no way (e.g. a push off the line)
  bool aborted = false;       ///< stopped half-way because the budget ran out (ok is false)
  double makespan_s = 0;
  double tardiness_s = 0;     ///< Σ max(0, end − due)
  double sum_end_s = 0;       ///< Σ task ends (a tie-break that guides the search)
  int switches = 0;           ///< clamp commands in total
  std::vector<JobTime> jobs;
  std::vector<std::vector<ClampCommand>> commands;  ///< per CAFE, when recorded
};

/// Lexicographic: ok, tardiness, makespan, switches, sum of ends.
bool better(const Timetable& a, const Timetable& b);

class Budget;

class Sgs {
 public:
  explicit Sgs(const Problem& problem);
  /// While set, run() polls `budget` every few jobs and gives up (Timetable::aborted)
  /// once it says stop.
  void abort_on(Budget* budget) { budget_ = budget; }
  /// Evaluates `sol`. `jit`: a CAFE leaves so as to arrive when its task may start
  /// (rather than at once), which keeps the line clear for the others.
  Timetable run(const Solution& sol, bool jit = true, bool record = false);
  /// Evaluates and keeps the order in which jobs were actually scheduled
  /// (precedence repair applied) in `order_out`.
  Timetable run_order(const Solution& sol, std::vector<int>& order_out, bool jit, bool record);

  /// Incremental use (branch-and-bound): start empty, then schedule jobs one at a
  /// time (their predecessors first). The object is copyable: a copy is a snapshot.
  void begin(bool record);
  bool step(int j, int b, double est, bool jit, JobTime& out) { return do_job(j, b, est, jit, out); }
  double busy_until(int c) const { return tr_[c].T; }
  double parked_at(int c) const { return tr_[c].P; }
  int switches() const { return switches_; }

 private:
  struct Track {
    std::vector<double> kt, kx;  // knots
    double T = 0;                // committed (busy) until
    double P = 0;                // parked position
    double next_cmd = 0;         // earliest issue time of the next command
    double last_arr = -1;        // effect time of the last stop
    int last_dir = 0;
    std::vector<ClampCommand> cmds;
  };
  struct Interval {
    double s, e;
  };
  struct ClampOn {
    double t;
    int group;
  };
  const Problem& p_;
  Budget* budget_ = nullptr;
  std::vector<Track> tr_;
  std::vector<Interval> moving_;   // sorted by start
  double max_leg_ = 0;             // longest interval in moving_
  std::vector<ClampOn> clamp_on_;  // sorted by time
  // scratch of the capacity checks: interval ends (−1) and starts (+1); an Sgs (each search has
  // its own) is used by one thread at a time
  mutable std::vector<std::pair<double, int>> events_;
  int next_group_ = 0;
  bool record_ = false;
  int switches_ = 0;

  void reset();
  double room_bound(int c, double P, double dist, int dir) const;
  bool push(int nb, double target, int dir);
  bool ensure_room(int c, double target, int dir);
  double resource_delay(double t, double dur, int k, int group) const;
  double cap_free_until(double t) const;
  void commit_leg(int c, double t, double dur, double to, int dir, int group, bool merge);
  bool move(int c, double to, double lb, double* arrival);
  bool leg(int c, double to, double lb, double* arrival);
  bool group_move(const std::vector<int>& members, const std::vector<int>& dirs, double dist, double lb,
                  double* depart);
  double lb_of(int c) const;
  bool do_job(int j, int b, double est, bool jit, JobTime& out);
};

/// A precedence-consistent version of `order` (stable: each job as early as its
/// predecessors allow).
std::vector<int> repair_order(const Problem& p, const std::vector<int>& order);

}  // namespace cafes::engine
