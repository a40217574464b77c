#pragma once
/// The messages between an executive and a rig (the CAFEs, or `cafes twin` standing in for
/// them), docs/control.md. Every message is one JSON object with a "type"; schemas in
/// data/schemas/control-message.schema.json. Times are schedule times: seconds since the
/// rig's `start`, on the rig's clock (telemetry carries it). Positions are CAFE centres
/// along the cable from the left anchor, m; z is the deflection from the anchor chord, up
/// positive, m.
///
/// executive → rig: `start`, `clamp`, `stop`, `task` (events, so the CAFEs know), `end`.
///
/// The rig's clock runs in one of two modes (Hello::lockstep): in real time, at `time_scale`
/// rig seconds per wall second whatever the executive does; in lock-step, the rig sends a
/// `tick` after the telemetry of each instant and advances to the next instant only after
/// the executive's `ack`: rig time stands still while the executive thinks, so a run's
/// outcome does not depend on how fast either side is scheduled (a simulated rig only).
/// rig → executive: `hello`, `telemetry`, `fault`, `tick` (lock-step clock only).
/// executive → rig, lock-step clock only: `ack`.
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cafes/models/kinematics.hpp"

namespace cafes::control {

/// Clamp state as telemetry reports it: one of the three cables, or the cam moving.
enum class ClampReport { lower, stationary, upper, switching };
const char* to_string(ClampReport clamp);
std::optional<ClampReport> clamp_report_from_string(const std::string& name);

/// rig → executive, once, on connection: who is on the line and how fast the clock runs.
struct Hello {
  std::string rig;                  ///< rig name
  std::vector<std::string> cafes;   ///< CAFE ids, left to right
  bool lockstep = false;            ///< "clock": "lockstep" (true) | "real-time"
  double time_scale = 1;            ///< schedule seconds per wall second (real time only)
  double telemetry_rate_hz = 50;    ///< telemetry per CAFE per schedule second
};

/// rig → executive, lock-step clock: the telemetry of instant `t_s` is complete; the rig
/// sent `messages` messages (telemetry, faults) since the previous tick (since `start` for
/// the first) and waits for the `ack` of this tick before it advances.
struct Tick {
  double t_s = 0;
  long long messages = 0;
};

/// executive → rig, lock-step clock: the executive has acted on the tick at `t_s`; it sent
/// `messages` messages (clamp, stop, task) since its previous ack (since `start` for the first).
struct Ack {
  double t_s = 0;
  long long messages = 0;
};

/// executive → rig: start the schedule clock at t = 0 now.
struct Start {};
/// executive → rig: the run is over.
struct End {};

/// executive → rig: switch `cafe`'s clamp to `clamp` so that the new velocity takes
/// effect at `effect_s` (the CAFE starts its cam engage_delay earlier). A command with the
/// `id` of one still pending replaces it (re-timing); once the cam has started it cannot.
struct ClampMessage {
  std::string id;        ///< unique within a run
  std::string cafe;
  ClampState clamp = ClampState::stationary;
  double effect_s = 0;   ///< s
};

/// executive → rig: clamp the stationary cable as soon as possible (`cafe` or "*" = all).
struct StopMessage {
  std::string cafe;
};

/// rig → executive: one CAFE's measured state.
struct Telemetry {
  double t_s = 0;
  std::string cafe;
  double x_m = 0;
  double z_m = 0;
  ClampReport clamp = ClampReport::stationary;
};

/// executive → rig (and the executive's log): a task starts or ends for one member.
struct TaskEvent {
  double t_s = 0;
  std::string cafe;
  std::string task;
  bool start = true;   ///< "start" | "end"
};

/// rig → executive: something went wrong with a CAFE or a command.
///   late-command: the command arrived after its cam had to start (started now);
///   cam-order, switch-time: command refused (not adjacent / too soon);
///   travel: the CAFE reached the end of its travel and stopped;
///   collision: two bodies touched, both stopped; lost: (executive) no telemetry.
struct Fault {
  double t_s = 0;
  std::string cafe;      ///< "" when not about one CAFE
  std::string code;
  std::string message;
};

using Message = std::variant<Hello, Start, End, ClampMessage, StopMessage, Telemetry, TaskEvent, Fault, Tick, Ack>;

nlohmann::json to_json(const Message& message);
/// Strict: unknown keys, missing keys, wrong types → InputError naming `source` and the path.
Message message_from_json(const nlohmann::json& json, const std::string& source);
/// The "type" of a message ("telemetry", "clamp", ...).
const char* type_name(const Message& message);

}  // namespace cafes::control
