#pragma once
/// The executive (`cafes execute`): plays a schedule on a rig through a Transport, reads
/// telemetry and, in closed loop (docs/control.md):
///
/// - re-times every clamp-off from the measured position and the measured strand speed so
///   the CAFE stops where the plan says (members of a carry share one instant), sent ahead
///   by the clamp lag it measures (how much later than the rig's engage delay its clamps
///   take effect, where motions begin and where clamp-offs stopped them);
/// - shifts a CAFE's later commands when its task started late (it arrived late or a crew
///   member did), and never sends a clamp-on that the guard rejects: the predicted motion
///   of every CAFE from its measured state (remaining commands, measured speed) must keep
///   neighbours apart (half bodies + min_gap_m), inside the travel range and within the
///   drive's max_clamped — the verifier's rules, for the measured state;
/// - re-plans the remaining tasks from the measured state (plan(), then verify_schedule()
///   of the new schedule) when a CAFE is lost (no telemetry for lost_after_s) or a command
///   has been held longer than hold_limit_s: moving CAFEs are stopped, tasks under way
///   finish, a lost CAFE stays where it was as an obstacle and its tasks go to the others.
///
/// Open loop only plays the schedule's commands and declares tasks at their planned times.
///
/// The executive follows the rig's clock (Hello::lockstep): in real time it estimates rig
/// time from the telemetry stamps and its wall clock (control/rig_clock.hpp); on a
/// lock-step rig it acts once per tick, at the tick's time, and acknowledges each tick, so
/// it never reads the wall clock as rig time and a run is deterministic.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"

namespace cafes::control {

class Transport;

struct ExecutiveOptions {
  bool open_loop = false;
  double lead_s = 1.0;             ///< send a command this long (schedule time) before its cam starts, s
  double lost_after_s = 0.5;       ///< no telemetry of a CAFE for this long (schedule time): lost, s
  double hold_limit_s = 5.0;       ///< a command held this long by the guard triggers a re-plan, s
  /// Wall-clock budget of a re-plan on a real-time rig (plan, schedule, verification; the
  /// planner gets 80 % of it), s.
  double replan_time_limit_s = 0.2;
  /// Work limit of a re-plan on a lock-step rig (PlanOptions::effort, ≈ s of search on a
  /// current CPU): the rig waits for the planner, and the same run gives the same re-plan
  /// on any machine.
  double replan_effort = 0.2;
  std::uint64_t seed = 1;
  double start_timeout_s = 30;     ///< wait for the rig's hello, wall s
  /// Give up (exit 1) when the run lasts longer than this, schedule s (0 = 3·makespan + 120 s).
  double max_duration_s = 0;
  /// Polled at every step (empty: never): once true, every CAFE that answers is commanded onto
  /// the stationary cable, no task is started, and the run ends when they all report standing
  /// (or, for one that does not, after lost_after_s more), with ExecutiveReport::stopped.
  std::function<bool()> terminate;
};

struct ExecutiveReport {
  int tasks = 0;
  int tasks_done = 0;
  int replans = 0;
  int commands_sent = 0;
  int retimings = 0;               ///< clamp-offs sent again with a new effect time
  int holds = 0;                   ///< commands the guard delayed
  int corrections = 0;             ///< moves to a task's place after a CAFE stopped away from it
  /// How much later than the rig's engage_delay_s its clamps take effect, as the closed loop
  /// measured it (median of the last 9 measurements at the starts and stops of motions), s.
  double clamp_lag_s = 0;
  std::vector<std::string> lost;   ///< CAFEs declared lost
  double duration_s = 0;           ///< schedule time at the end
  bool complete = false;           ///< every task done
  bool stopped = false;            ///< ended by ExecutiveOptions::terminate
  std::string reason;              ///< why not complete
};

/// Runs the schedule. `log` receives every line of the executive's log (docs/control.md).
ExecutiveReport run_executive(const Scenario& scenario, const Schedule& schedule, Transport& transport,
                              const ExecutiveOptions& options, const std::function<void(const nlohmann::json&)>& log);

}  // namespace cafes::control
