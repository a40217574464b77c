#pragma once
/// A digital twin of a rig (`cafes twin`): CAFEs that obey clamp commands through the clamp
/// kinematics (models/kinematics.hpp) and the dynamic model (models/dynamics.hpp: sag and
/// transients in z), with documented, seeded faults (docs/control.md):
///
/// - speed error: the strands run at speed·(1 + speed_error);
/// - slip: a CAFE's clamp slips, it moves at the strand speed·(1 − slip);
/// - engage jitter: each command's effect is off by a uniform draw in [−jitter, +jitter];
/// - knots: each time `knot_every_m` of drive cable has passed the rollers, every CAFE
///   clamped on a moving strand jumps by `knot_jump_m` in its direction of motion;
/// - lost CAFE: from a schedule time on it clamps the stationary cable and stops answering
///   (no telemetry, commands ignored).
///
/// The CAFE side of a command: the cam starts at effect_s − the rig's engage delay (the
/// delay the executive plans with) and takes the twin's true engage delay (+ jitter) to grab
/// the new cable; telemetry reports "switching" for the true switch time after the start.
/// A command whose cam start has passed when it arrives starts at once (fault
/// "late-command"); a command that is not adjacent in the cam order or comes sooner than the
/// switch time after the last one is refused ("cam-order", "switch-time"). A CAFE that
/// reaches the end of its travel or touches a neighbour stops ("travel", "collision").
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "cafes/control/protocol.hpp"
#include "cafes/models/dynamics.hpp"
#include "cafes/planner/motion/scenario.hpp"

namespace cafes::control {

struct TwinFaults {
  std::uint64_t seed = 1;
  double speed_error = 0;                  ///< fraction of the strand speed (0.03 = +3 %)
  double knot_every_m = 0;                 ///< drive cable between knots, m (0 = no knots)
  double knot_jump_m = 0;                  ///< jump at each knot, m (sign: along the motion)
  double engage_jitter_s = 0;              ///< half-width of the uniform effect-time error, s
  std::optional<double> engage_delay_s;    ///< true engage delay, s (default: the rig's)
  std::optional<double> switch_time_s;     ///< true cam time, s (default: the rig's)
  std::vector<std::pair<std::string, double>> slips;   ///< CAFE, fraction
  std::vector<std::pair<std::string, double>> losses;  ///< CAFE, schedule time it is lost, s
  double noise_m = 0;                      ///< std. dev. of the telemetry's x and z noise, m
  std::optional<double> pretension_N;      ///< true pretension per cable, N (default: the rig's)
  std::optional<double> damping_N_s_per_m; ///< true vertical damping, N·s/m (default: the rig's)
};

struct TwinOptions {
  double telemetry_rate_hz = 50;           ///< telemetry per CAFE per schedule second
  bool transients = true;                  ///< integrate the dynamics (false: static sag only)
  TwinFaults faults;
};

/// The simulated rig, advanced in schedule time by its owner (run_twin or a test).
class Twin {
 public:
  Twin(const Scenario& scenario, const TwinOptions& options);
  ~Twin();

  const Scenario& scenario() const;
  double time() const;
  /// A command received at schedule time `now_s` (>= time()).
  std::vector<Fault> command(const ClampMessage& command, double now_s);
  /// `stop` for one CAFE or "*".
  std::vector<Fault> stop(const std::string& cafe, double now_s);
  /// Advances to t_s, applying every cam start, clamp effect, knot and loss on the way.
  std::vector<Fault> advance(double t_s);
  /// Telemetry of every CAFE that still answers (with the measurement noise).
  std::vector<Telemetry> telemetry();
  /// The true state of every CAFE (no noise, lost ones included).
  std::vector<Telemetry> truth() const;
  /// True strand speed, m/s.
  double true_speed_mps() const;
  double telemetry_rate_hz() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class Transport;
struct TwinRun {
  double duration_s = 0;         ///< schedule time simulated
  double wall_s = 0;
  long long telemetry_sent = 0;
  long long commands = 0;
  long long faults = 0;
  bool stopped = false;          ///< ended by `stop`
};

/// How the twin's clock runs (docs/control.md, "Time base").
struct TwinClock {
  /// false: real time, `time_scale` schedule seconds per wall second whatever the executive
  /// does. true: lock-step, after the telemetry of each instant the twin sends a `tick` and
  /// waits for the executive's `ack` before it advances to the next instant (the outcome of
  /// a run then depends neither on the machine's load nor on the link).
  bool lockstep = false;
  double time_scale = 1;
  double ack_timeout_s = 300;   ///< lock-step: wall seconds to wait for an ack before giving up
};

/// Serves one executive over `transport`: sends `hello`, waits for `start`, then runs the
/// clock (`clock`), obeying commands and sending telemetry, until `end`, a closed transport
/// or `max_duration_s`. `on_truth` gets the true state of every CAFE at every telemetry
/// instant (the twin's log). `stop` (empty: never) is polled at every instant and while
/// waiting for `start`: true ends the run there (TwinRun::stopped).
TwinRun run_twin(Twin& twin, Transport& transport, const TwinClock& clock, double max_duration_s,
                 const std::function<void(const Telemetry&)>& on_truth, double start_timeout_s = 60,
                 const std::function<bool()>& stop = {});

}  // namespace cafes::control
