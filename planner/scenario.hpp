#pragma once
/// A planning problem (`cafes.scenario/1`): a rig, the CAFEs on it and the tasks.
///
/// Typed and validated; the planner, the verifier and the simulator work on this,
/// never on JSON. Indices (`cafes`, `after`) refer to Scenario::cafes / ::tasks.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "models/rig.hpp"

namespace cafes {

class JsonView;

struct CafeSpec {
  std::string id;
  double position_m = 0;       ///< start position (centre) along the cable, m
  double mass_kg = 1.4;        ///< kg
  double length_m = 0;         ///< body length along the cable, m
  double zone_min_m = 0;       ///< the centre stays in [zone_min_m, zone_max_m], m;
  double zone_max_m = 0;       ///<   without a zone: the rig's travel range
  bool has_zone = false;
  double ready_s = 0;          ///< earliest time of its first command, s
};

enum class TaskKind { visit, carry, mirror };
const char* to_string(TaskKind kind);

struct TaskSpec {
  std::string id;
  TaskKind kind = TaskKind::visit;
  /// visit: centre of the group during the dwell; carry: centre at the pick;
  /// mirror: the centre of symmetry (center_m), m.
  double position_m = 0;
  double duration_s = 0;           ///< visit dwell; carry: pick dwell; mirror: 0, s
  int crew = 1;                    ///< number of CAFEs needed together (k)
  std::vector<int> cafes;          ///< fixed members (Scenario::cafes indices), left to right; empty = any
  double separation_m = 0;         ///< centre distance of neighbouring members (k >= 2), m
  std::vector<int> after;          ///< tasks (indices) that must end before this one starts
  double release_s = 0;            ///< earliest start, s
  std::optional<double> due_s;     ///< latest end, s
  double payload_kg = 0;           ///< total payload carried by the crew, kg (shared equally)
  // carry
  double to_m = 0;                 ///< centre of the group at the place, m
  double place_duration_s = 0;     ///< dwell at the place, s
  // mirror (crew = 2): members at center ∓ separation/2
  double from_separation_m = 0;    ///< separation at the start of the move, m
  double to_separation_m = 0;      ///< separation at its end, m
};

struct ScenarioOptions {
  double time_limit_s = 2.0;
  std::uint64_t seed = 1;
};

struct Scenario {
  std::string name;
  std::string source;              ///< file it was read from (for messages)
  Rig rig;
  std::vector<CafeSpec> cafes;     ///< sorted left to right by start position
  std::vector<TaskSpec> tasks;
  ScenarioOptions options;

  int cafe_index(const std::string& id) const;  ///< −1 if unknown
  int task_index(const std::string& id) const;  ///< −1 if unknown
};

/// Reads and validates a scenario (DESIGN.md §7). Malformed input → InputError (exit 2).
/// Well-formed but impossible problems (a task no CAFE can reach, a due time no
/// schedule can meet) → Infeasible (exit 1) with the task and the reason.
Scenario scenario_from_json(const JsonView& view);
Scenario load_scenario_file(const std::string& path);

}  // namespace cafes
