#pragma once
/// A planned house as a `cafes.house-schedule/1` document and as an SVG plan view. JSON
/// only here, at the edge.
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "cafes/planner/house/plan_house.hpp"

namespace cafes {

/// Per line its y, the scenario it planned (inline `cafes.scenario/1`), its schedule
/// (inline `cafes.schedule/2`, null without a verified one), makespan, lower bound,
/// status, work and utilisation; the house makespan; the unassigned tasks with their
/// reasons. Nothing in it depends on the number of planning threads or on the clock.
nlohmann::json house_schedule_to_json(const HouseTasks& house, const HousePlan& plan);

/// The plan view: the house, its beds and obstacles, the lines coloured by utilisation
/// (labelled with CAFEs, tasks and makespan), every task as a dot in its line's colour,
/// unassigned tasks as red crosses.
std::string house_svg(const HouseTasks& house, const HousePlan& plan);

}  // namespace cafes
