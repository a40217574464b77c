#pragma once
// Every lower bound of planner/motion/engine/bounds.hpp computed on its own, by name, so the
// tests can hold each of them against an optimum or a verified makespan.
#include <string>
#include <utility>
#include <vector>

#include "cafes/planner/motion/engine/bounds.hpp"

namespace cafes::test {

using NamedBounds = std::vector<std::pair<std::string, double>>;

inline NamedBounds bound_parts(const engine::Problem& p) {
  const engine::Bounds base = engine::lower_bounds(p);
  return {{"base", base.lower_bound_s},
          {"workload", engine::workload_bound(p)},
          {"interference", engine::interference_bound(p, base)},
          {"window split", engine::window_split_bound(p, base)},
          {"sequence", engine::sequence_bound(p, base)},
          {"drive", engine::drive_bound(p)},
          {"assignment", engine::assignment_bound(p)},
          {"assignment (range ends thinned)", engine::assignment_bound(p, 2.0 * p.n_cafes)},
          {"strong", engine::strong_bounds(p, base).lower_bound_s}};
}

/// The bounds of `scenario` compiled with `stagger_s`; empty when it compiles as infeasible.
inline NamedBounds bound_parts(const Scenario& scenario, double stagger_s = 0) {
  const engine::CompileResult cr = engine::compile(scenario, stagger_s);
  if (cr.infeasible) return {};
  return bound_parts(cr.problem);
}

}  // namespace cafes::test
