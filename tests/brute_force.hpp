#pragma once
// Brute-force oracles for the planner tests, written apart from the engine.
#include <vector>

#include "bench/qcsp_instance.hpp"
#include "planner/scenario.hpp"

namespace cafes::brute {

/// The best unidirectional QCSP schedule by enumeration of all q^n assignments and
/// both sweep directions: a line-by-line port of data/benchmarks/qcsp/uds_reference.py.
/// Returns a negative value when no assignment has a unidirectional schedule.
double uds_best(const qcsp::Instance& inst);
/// The reference evaluator for one assignment (0-based cranes) and direction; < 0 if infeasible.
double uds_evaluate(const qcsp::Instance& inst, const std::vector<int>& assign, bool upward);

}  // namespace cafes::brute
