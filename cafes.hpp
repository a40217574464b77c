#pragma once
/// The cafes library in one include: `#include <cafes/cafes.hpp>` and link `cafes::cafes`.
///
///   Rig rig = load_rig_file("epfl-1.5m.json");
///   SagResult s = solve_sag(rig, {{0.643, 1.4}, {0.857, 1.4}});        // static sag
///   Scenario sc = load_scenario_file("mixed-mode-lab.json");
///   PlanResult p = plan(sc, PlanOptions{});                             // clamp timetables
///   Schedule sch = build_schedule(sc, p);
///   std::vector<Violation> v = verify_schedule(sc, sch);               // independent check
///   ScheduleSimulation sim = simulate(sc, sch);                         // dynamics
///   DesignResult d = design_greenhouse(load_greenhouse_file("venlo-50x12.json"));
///
/// Every document the CLI writes has its builder here too (sag_to_json, scale_to_json,
/// schedule_to_json, verification_to_json, simulation_to_json, design_to_json).
/// Bad input throws cafes::InputError (where() is the JSON path or option); a problem
/// without an answer throws cafes::Infeasible or returns a typed status. docs/library.md
/// has the details.
#include "cafes/core/error.hpp"
#include "cafes/core/version.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/models/dynamics.hpp"
#include "cafes/models/rig.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/models/sag_report.hpp"
#include "cafes/models/scale.hpp"
#include "cafes/planner/design/design.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "cafes/planner/design/report.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/simulation.hpp"
#include "cafes/planner/motion/verify.hpp"
