#pragma once
/// Replaying a schedule on the dynamic model (models/dynamics.hpp), as `cafes simulate`
/// does, and its document (`cafes.simulation/2`).
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cafes/models/dynamics.hpp"

namespace cafes {

struct Scenario;
struct Schedule;

struct ScheduleSimulationOptions {
  DynamicsOptions model;          ///< the dynamic model's refinements
  double dt_s = 0.01;             ///< output sampling interval, s (> 0)
  double tail_s = 3.0;            ///< simulated time after the last motion, s (>= 0)
  double settle_fraction = 0.05;  ///< settling band, fraction of the peak (0, 1)
  double settle_floor_m = 1e-6;   ///< smallest settling band, m (>= 0)
  bool payloads = true;           ///< load the CAFEs with their tasks' payloads
  bool record_series = false;     ///< keep the sampled series (CSV, chart)
  int jobs = 0;                   ///< threads integrating the bays, 1 … 256; 0 = one per hardware thread (the result does not depend on it)
  std::function<bool()> terminate;  ///< the caller's stop, SimulationSettings::terminate (empty: none)
};

/// A finished replay: what went in and what came out.
struct ScheduleSimulation {
  std::string scenario;           ///< scenario name
  ScheduleSimulationOptions options;  ///< as given, without `terminate` (which may capture the caller's state)
  DynamicsModel model;
  SimulationResult result;
};

/// The CAFEs' motions from the scenario (masses, start positions, payloads) and the
/// schedule (trajectories). Every inconsistency is an InputError naming the schedule
/// path (`schedule_source: $.cafes[i]...`). With `payloads`, each CAFE carries its share
/// of its tasks' payloads.
std::vector<CafeMotion> cafe_motions(const Scenario& scenario, const Schedule& schedule,
                                     const std::string& schedule_source, bool payloads);

/// Throws InputError naming the field ("dt_s", "cable_nodes", ...) of the first option
/// out of range.
void validate(const ScheduleSimulationOptions& options);

/// Replays `schedule` from the static equilibrium at t = 0 until the later of its
/// makespan and the last motion, plus `tail_s`. Bad options, a run beyond the work limits
/// (docs/limits.md) or a schedule that does not fit the scenario throw InputError
/// (options by field name, the schedule by its path).
ScheduleSimulation simulate(const Scenario& scenario, const Schedule& schedule,
                            const ScheduleSimulationOptions& options = {});

/// The simulation as a `cafes.simulation/2` document.
nlohmann::json simulation_to_json(const ScheduleSimulation& simulation);

}  // namespace cafes
