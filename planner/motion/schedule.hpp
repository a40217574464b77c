#pragma once
/// The schedule document (`cafes.schedule/2`), what controllers execute (docs/planning.md).
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cafes/models/kinematics.hpp"

namespace cafes {

class JsonView;
struct Scenario;
struct PlanResult;

struct ScheduledTask {
  std::string task;
  std::string phase;       ///< "" for visit and mirror; "pick" | "place" for carry
  double start_s = 0;
  double end_s = 0;
  double position_m = 0;   ///< this CAFE's own position during the task (mirror: at its start), m
  double end_position_m = 0; ///< mirror: this CAFE's position at the end, m (else = position_m)
  double sag_m = 0;        ///< static sag at this CAFE at start_s (all CAFEs' positions and payloads), m;
                           ///< NaN when a hand-made schedule leaves it out
};

struct CafeSchedule {
  std::string id;
  std::vector<ClampCommand> commands;
  std::vector<Knot> trajectory;
  std::vector<ScheduledTask> tasks;
};

struct Schedule {
  std::string source;      ///< the document it was read from (for messages); "" when built
  std::string scenario;
  std::string start_time;  ///< absolute UTC time of t = 0 (ISO 8601, docs/formats.md); "" = none
  std::string status;      ///< "optimal" | "feasible"
  std::string stopped;     ///< "signal" when a signal stopped the search early; "" (not written) otherwise
  double makespan_s = 0;
  double lower_bound_s = 0;
  double speed_mps = 0;
  double switch_time_s = 0;
  double engage_delay_s = 0;
  std::vector<CafeSchedule> cafes;
};

/// Builds the document from a plan: the commands on the 1 µs grid (moved so that the
/// positions they produce do not drift from the plan's), trajectories from them (ending
/// at the makespan), one entry per member and task (carry: a pick and a place entry) with
/// the CAFE's own position from its trajectory, and `sag_m` from the rig's sag model at
/// the entry's start with every CAFE where it is then, each loaded by its mass plus the
/// payloads it holds then (payload_holds). Entries sorted by start. Every time is a whole
/// number of µs, every position and sag a whole number of µm: what is written is exactly
/// what the verifier checks.
Schedule build_schedule(const Scenario& scenario, const PlanResult& plan);

/// Static sag at each CAFE (Scenario::cafes order) for the given positions (m) and
/// payloads (kg, added to each CAFE's mass), with the rig's sag model; CAFEs at an
/// anchor (position <= 0 or >= span) carry no sag.
std::vector<double> static_sag_at(const Scenario& scenario, const std::vector<double>& positions_m,
                                  const std::vector<double>& payload_kg);
/// The same for CAFE `cafe` alone: the supports pin the cable, so only the span between
/// the supports (or anchors) around it is solved, with the CAFEs standing in it — what
/// static_sag_at gives for that CAFE, at the cost of one span. A CAFE on a support or an
/// anchor (within the model's 1 µm) carries no sag.
double static_sag_of(const Scenario& scenario, const std::vector<double>& positions_m,
                     const std::vector<double>& payload_kg, int cafe);

/// A task's payload as one CAFE holds it: the one rule for who carries what when, used by
/// the schedule's sag_m, the verifier and the simulation.
struct PayloadHold {
  int cafe = 0;        ///< Scenario::cafes index
  int task = 0;        ///< Scenario::tasks index
  double start_s = 0;  ///< from the start of its first entry of the task (carry: the pick), s
  double end_s = 0;    ///< to the end of its last (carry: the place), s
  double mass_kg = 0;  ///< its share: the payload divided equally among the members with entries, kg
};

/// Every payload hold of `schedule` (tasks with a payload; entries of CAFEs or tasks the
/// scenario does not know are skipped).
std::vector<PayloadHold> payload_holds(const Scenario& scenario, const Schedule& schedule);
/// The payload each of `cafes` CAFEs holds at t (the holds with start_s <= t < end_s), kg.
std::vector<double> payloads_at(const std::vector<PayloadHold>& holds, std::size_t cafes, double t_s);

nlohmann::json schedule_to_json(const Schedule& schedule);
/// Reads any schedule (ours or hand-made), validating its structure and the fields that
/// repeat others (a command's `seq`, `effect_s`, `direction`; `events` against the commands).
Schedule schedule_from_json(const JsonView& view);
Schedule load_schedule_file(const std::string& path);

}  // namespace cafes
