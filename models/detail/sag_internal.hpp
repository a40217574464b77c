#pragma once
/// Internals shared by the static sag solvers (models/sag*.cpp). Not a public API.
#include <cstddef>
#include <vector>

#include "cafes/models/rig.hpp"
#include "cafes/models/sag.hpp"

namespace cafes::sag_detail {

/// A node of the line: anchor, support or (merged) load.
struct Node {
  double x_m;       ///< straight-state position along the chord, m
  double weight_N;  ///< total weight of the loads at this node, N (vertical)
  bool pinned;      ///< anchor or support
};

/// The line's nodes, left to right, and where each load went.
struct Line {
  std::vector<Node> nodes;
  std::vector<std::size_t> load_node;    ///< node index of each input load (input order)
  std::vector<std::size_t> pinned;       ///< indices of pinned nodes, left to right (anchors + supports)
};

/// Validates the loads (CAFES_REQUIRE) and builds the node list.
Line build_line(const Rig& rig, const std::vector<PointLoad>& loads);

/// Sizes the result vectors for `line` and fills positions and per-load sags
/// (after node_sag_m is set use finish()).
void prepare(SagResult& result, const Line& line);
/// Fills sag_m from node_sag_m, max tension, anchor_load_total_N, and a default max sag
/// (the largest node sag) unless the solver already set a larger one.
void finish(SagResult& result, const Line& line);

/// Bending moment (N·m) of a simply supported span [x0, x1] at the nodes
/// first..last (inclusive, sorted, inside the span) carrying the node loads `w` (N,
/// down +) and a uniform load q (N/m): out[i − first].
void span_moments(const std::vector<double>& x, const std::vector<double>& w, std::size_t first, std::size_t last,
                  double q_N_per_m, std::vector<double>& out);

}  // namespace cafes::sag_detail
