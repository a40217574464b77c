#pragma once
/// A day's work in a designed greenhouse (`cafes.house-tasks/1`), the input of
/// `cafes plan-house`: the design (`cafes.design/3`, inline or a path), the greenhouse it
/// was made for (`cafes.greenhouse/1`, inline or a path) and the tasks at plan positions.
///
/// Frame: the greenhouse's plan view, x along the lines, y across, m; times in s from
/// the start of the day.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cafes/planner/design/design.hpp"
#include "cafes/planner/design/greenhouse.hpp"

namespace cafes {

class JsonView;

/// One task of the day, anywhere in the house.
struct HouseTask {
  std::string id;
  double x_m = 0, y_m = 0;     ///< the plant (plan position), m
  double duration_s = 0;       ///< time at the plant, s
  int crew = 1;                ///< CAFEs working together (> 1: a cooperative task)
  double separation_m = 0;     ///< centre distance of neighbouring crew members (crew > 1), m
  double payload_kg = 0;       ///< held by the crew during the task, shared equally, kg
  double release_s = 0;        ///< earliest start, s
  std::optional<double> due_s; ///< latest end, s
};

struct HouseTaskOptions {
  double time_limit_s = 10;    ///< the planner's safety stop per line, s
  /// The planner's deterministic work limit per line (PlanOptions::effort, about that
  /// many seconds of evaluations); 0: none, each line searches until the time limit.
  double effort = 1;
  std::uint64_t seed = 1;      ///< the planner's seed (every line)
};

struct HouseTasks {
  std::string name;
  std::string source;          ///< file it was read from (for messages)
  Greenhouse greenhouse;
  DesignResult design;         ///< the design's lines (y, supports, pretension, CAFEs)
  std::vector<HouseTask> tasks;
  HouseTaskOptions options;
};

/// Reads and validates a house task list. Every problem throws InputError naming the
/// JSON path and the reason: the design must be feasible and made for this greenhouse
/// (same name, lines inside the house, supports inside the span, CAFE counts that fit),
/// task ids unique, plants inside the house, a crew's separation at least body + gap, a
/// due time no earlier than release + duration, each member's share of the payload within
/// the CAFE payload the lines were designed for and within what the clamp holds.
HouseTasks house_tasks_from_json(const JsonView& view);
HouseTasks load_house_tasks_file(const std::string& path);

}  // namespace cafes
