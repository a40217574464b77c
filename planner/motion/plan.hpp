#pragma once
/// The motion planner: assigns, sequences and times every task of a Scenario and
/// returns each CAFE's clamp commands.
///
/// Times below are command/effect times in s from the start of the plan; all
/// positions are CAFE centres along the cable, m.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cafes/models/kinematics.hpp"
#include "cafes/planner/motion/scenario.hpp"

namespace cafes {

enum class PlanStatus {
  optimal,      ///< the lower bound proves the makespan
  feasible,     ///< a verified schedule, optimality not proven
  infeasible,   ///< proven: no schedule exists (reason says which task / constraint)
  timeout,      ///< no schedule found within the time limit
};
const char* to_string(PlanStatus status);

/// When one task is done and by whom.
struct TaskTiming {
  std::vector<int> cafes;    ///< members, left to right (Scenario::cafes indices)
  double start_s = 0;        ///< visit: dwell start; carry: pick start; mirror: move start
  double end_s = 0;          ///< visit: dwell end; carry: place end; mirror: move end
  double pick_end_s = 0;     ///< carry only: end of the pick dwell (the move starts)
  double place_start_s = 0;  ///< carry only: arrival at the place
};

/// What the search reports while it runs (PlanOptions::on_progress).
struct PlanProgress {
  double elapsed_s;
  double time_limit_s;       ///< the limit it runs against
  double best_makespan_s;    ///< +inf while none
  double lower_bound_s;
  long long evaluations;     ///< timetable evaluations so far
};

/// Why the search ended.
enum class StopReason {
  none,         ///< no search ran (infeasible, empty problem)
  optimal,      ///< the lower bound reached the best makespan: nothing left to find
  time_limit,   ///< PlanOptions::time_limit_s ran out
  work_limit,   ///< the deterministic work limit (PlanOptions::effort) was used up
  cancelled,    ///< PlanOptions::terminate returned true
  exhausted,    ///< nothing left to try (a tiny problem whose every alternative was evaluated)
};
const char* to_string(StopReason reason);

/// A previous solution to start from (PlanOptions::warm_start): per CAFE (by id) the
/// tasks (by id) it did or was to do, in its order. A crew task is listed under each of
/// its members; a carry may be listed twice in a row (pick, place). The planner repairs
/// it, never trusts it: unknown CAFE or task ids are skipped, a task listed under CAFEs
/// that cannot do it together (not neighbours, wrong count, outside their reach) goes to
/// the nearest block that can, and tasks it does not mention are inserted by the
/// planner. Its schedule is evaluated first, so the result is never worse than it.
///
/// The per-CAFE sequences alone do not say how the CAFEs' tasks interleave; the planner
/// interleaves them as its dispatching would. With `start_s` given (a schedule's start
/// times: warm_start_from fills them) it also evaluates the tasks in the order of those
/// starts and starts from the better of the two. The planner's own schedules are, wherever
/// that is no worse, what their start order gives, so such a schedule comes back as it was
/// (docs/planning.md gives how often).
struct WarmStart {
  struct Cafe {
    std::string id;
    std::vector<std::string> tasks;
    /// Empty, or one per entry of `tasks`: when it was to start, s, on any one clock
    /// shared by all CAFEs (only the order matters).
    std::vector<double> start_s;
  };
  std::vector<Cafe> cafes;
};

/// The most searches PlanOptions::threads may run side by side.
constexpr int kMaxPlanThreads = 64;
/// One search per hardware thread (at least 1, at most kMaxPlanThreads): what `cafes plan`
/// runs without --threads.
int hardware_plan_threads();

/// The search's options. plan() is reentrant: any number of threads may plan at once
/// (each with its own options); the callbacks are called only from the thread that
/// called plan().
struct PlanOptions {
  /// Wall-clock budget of the search, s (from the call of plan(), compile and bounds
  /// included). The search is anytime: it runs until this limit, a proof of optimality
  /// or `terminate`, and returns the best schedule found.
  double time_limit_s = 2.0;
  std::uint64_t seed = 1;    ///< seeds give independent random streams
  double stagger_s = 0.0;    ///< min time between clamp-on events of different CAFEs (groups excepted)
  /// Deterministic work limit. 0 (default): none, the time limit decides. > 0: the
  /// search also stops after `effort` units of work (1 ≈ a second of evaluations on a
  /// current CPU, counted in evaluated job steps), and its phases are scheduled by that
  /// count instead of the clock — the same input and seed then give the same schedule
  /// on any machine as long as the time limit is not reached first.
  double effort = 0.0;
  /// Termination condition (as OMPL's PlannerTerminationCondition): polled by the
  /// search at least every few milliseconds; returning true stops it, and plan() returns
  /// the best schedule found so far (stopped = cancelled). Must be cheap and
  /// thread-safe (e.g. read an atomic flag).
  std::function<bool()> terminate;
  /// Called when the best makespan improves and at least every `progress_interval_s`.
  std::function<void(const PlanProgress&)> on_progress;
  double progress_interval_s = 0.25;
  /// Start from a previous solution (re-planning after a change), see WarmStart.
  std::optional<WarmStart> warm_start;
  /// Searches run side by side, one per thread, each with its own random stream (the
  /// first with `seed`'s, so that 1 gives the single search), on the same compiled
  /// problem and bound; the best schedule wins (ties: the first search's). Only the
  /// first runs the exact phases, only the others the two-pass runs (QCSP-like problems).
  /// With a time limit each runs to the limit, and one that
  /// proves its best optimal stops the others; with `effort` each does that work, only the
  /// first's proof stops the others (its schedule is then taken), and the schedule is the
  /// same on any machine for the same `threads`. on_progress is called from the first
  /// search's thread, the calling one. 1 ≤ threads ≤ kMaxPlanThreads.
  int threads = 1;
};

struct PlanResult {
  PlanStatus status = PlanStatus::timeout;
  std::string reason;                              ///< for infeasible / timeout
  double makespan_s = 0;
  double lower_bound_s = 0;
  std::vector<std::vector<ClampCommand>> commands; ///< per CAFE (Scenario::cafes order)
  std::vector<TaskTiming> tasks;                   ///< per task (Scenario::tasks order)
  // search statistics
  StopReason stopped = StopReason::none;           ///< why the search ended
  long long evaluations = 0;                       ///< of all searches
  int searches = 0;                                ///< searches run side by side (0: none ran)
  int best_search = 0;                             ///< whose schedule this is (0: the first, with `seed`'s stream)
  double elapsed_s = 0;
};

/// Plans `scenario`. Never throws for infeasible problems: returns a typed status.
/// With `effort` > 0 deterministic for a given seed (unless the time limit cuts the work
/// short); otherwise the best schedule found within the time limit.
PlanResult plan(const Scenario& scenario, const PlanOptions& options);

struct Schedule;
/// The warm start a schedule describes: each CAFE's tasks in the order of their start, with
/// their start times.
WarmStart warm_start_from(const Schedule& schedule);

}  // namespace cafes
