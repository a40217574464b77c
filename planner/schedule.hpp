#pragma once
/// The schedule document (`cafes.schedule/1`), what controllers execute.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "models/kinematics.hpp"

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
  double sag_m = 0;        ///< static sag at this CAFE then (all CAFEs' positions and payloads), m
};

struct CafeSchedule {
  std::string id;
  std::vector<ClampCommand> commands;
  std::vector<Knot> trajectory;
  std::vector<ScheduledTask> tasks;
};

struct Schedule {
  std::string scenario;
  std::string status;      ///< "optimal" | "feasible"
  double makespan_s = 0;
  double lower_bound_s = 0;
  double speed_mps = 0;
  double switch_time_s = 0;
  double engage_delay_s = 0;
  std::vector<CafeSchedule> cafes;
};

/// Builds the document from a plan: trajectories from the commands, each task's
/// positions and sag from the rig's sag model.
Schedule build_schedule(const Scenario& scenario, const PlanResult& plan);

nlohmann::json schedule_to_json(const Schedule& schedule);
/// Reads any schedule (ours or hand-made), validating its structure.
Schedule schedule_from_json(const JsonView& view);
Schedule load_schedule_file(const std::string& path);

}  // namespace cafes
