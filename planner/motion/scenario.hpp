#pragma once
/// A planning problem (`cafes.scenario/1`): a rig, the CAFEs on it and the tasks.
///
/// Typed and validated; the planner, the verifier and the simulator work on this,
/// never on JSON. Indices (`cafes`, `after`) refer to Scenario::cafes / ::tasks.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cafes/models/rig.hpp"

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
  double ready_s = 0;          ///< earliest time of its first command and of its first task, s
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
  double stagger_s = 0.0;          ///< min time between clamp-on commands of different CAFEs (same instant = one group), s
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

  /// Least centre distance of CAFEs `left` and `right` (neighbours): half bodies + min_gap, m.
  double required_distance_m(int left, int right) const;
  /// Offset of member `member` (0-based, left to right) of a crew of `crew` from the
  /// crew's centre: (member − (crew − 1)/2)·separation, m.
  static double member_offset_m(int member, int crew, double separation_m);
};

/// Checks a scenario, read or built in code: values and ranges (finite numbers, masses
/// > 0, durations >= 0, ...), unique non-empty ids, CAFEs sorted left to right without
/// overlapping starts, zones within the travel range, crews (size, fixed members that are
/// neighbours, a mirror crew of 2), `after` indices without cycles, every task inside the
/// travel range and an eligible zone with a separation the bodies can take, loads
/// (check_cafe_load: each CAFE's mass, and the share of a task's payload for every CAFE
/// that may do it: the clamp must hold it), due times not below release + task time or
/// the nearest crew's reach → InputError naming the JSON path (`source: $.tasks[3]...`;
/// for a scenario built in code, the path of the field it would have in a document).
/// Well-formed problems that the whole picture makes impossible (a task hemmed in by
/// the other CAFEs' bodies, a precedence chain overrunning a due time, a crew that must
/// ride together beyond the drive's max_clamped) → Infeasible (exit 1) with the task and
/// the reason.
///
/// The clamp holding check applies when the rig describes its clamp contact
/// (Clamp::check_holding); rigs that give only the clamp timing (e.g. benchmark
/// translations) are not checked.
void validate(const Scenario& scenario);

/// Reads a scenario: per-entity readers check the document's structure (types, missing
/// fields, unknown kinds, ids that name nothing), then validate() checks the rest.
///
/// Conventions fixed here: cafes are sorted left to right by start position (ids
/// kept); a task's fixed members (`cafe` / `cafes` list) are sorted left to right; a
/// zone is clipped to the travel range; carry `place_duration_s` defaults to
/// `duration_s`; a mirror task takes `center_m` (or `position_m`) into
/// TaskSpec::position_m and has no dwell.
Scenario scenario_from_json(const JsonView& view);
Scenario load_scenario_file(const std::string& path);

}  // namespace cafes
