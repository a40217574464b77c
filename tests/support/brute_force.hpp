#pragma once
// Brute-force oracles for the planner tests, written apart from the engine.
#include <vector>

#include "tests/support/qcsp_instance.hpp"
#include "cafes/planner/motion/scenario.hpp"

namespace cafes::brute {

/// The best unidirectional QCSP schedule by enumeration of all q^n assignments and
/// both sweep directions: a line-by-line port of data/benchmarks/qcsp/uds_reference.py.
/// Returns a negative value when no assignment has a unidirectional schedule.
double uds_best(const qcsp::Instance& inst);
/// The reference evaluator for one assignment (0-based cranes) and direction; < 0 if infeasible.
double uds_evaluate(const qcsp::Instance& inst, const std::vector<int>& assign, bool upward);
/// Steps `assign` (0-based cranes per task) to the next of the q^n assignments, the first task's
/// crane counting fastest; false (and all zero again) after the last.
bool next_assignment(const qcsp::Instance& inst, std::vector<int>& assign);

}  // namespace cafes::brute

namespace cafes::brute {

/// The exact optimum makespan of a tiny scenario by breadth-first search over time
/// in steps of 1/2: every CAFE's position, clamp (velocity) and switch cool-down and
/// every task's progress form the state; at each step each CAFE may switch its clamp
/// (one adjacent cam step, or to any state when switch_time is 0), then all move for
/// 1/2, and stationary CAFEs at a task's slots may work on it.
///
/// It is the optimum over all schedules whose clamp events fall on the grid of 1/2.
/// With speed 1 and integral data (positions, crew slots, durations, releases, ready
/// times, switch time, engage delay) the optimum lies on that grid: clamp timing,
/// precedence and stops at task slots are integral difference constraints, and two
/// CAFEs closing in on each other head-on meet at half-integers. The tests also check
/// that the planner never beats it, which would refute the grid.
///
/// Supports visit tasks (crew ≥ 1, separation, fixed CAFEs, release, `after`),
/// zones, travel range, drive capacity, switch time, engage delay and ready times
/// (a CAFE neither commands nor works before its ready time). Returns −1 when no
/// schedule is found within `max_steps` half-steps.
double optimum_makespan(const Scenario& scenario, int max_steps = 80);

}  // namespace cafes::brute
