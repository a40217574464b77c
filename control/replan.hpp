#pragma once
/// The measured state a re-plan starts from (control/executive.hpp, docs/control.md "Re-plan"):
/// start positions the planner accepts, and which remaining tasks the CAFEs that still answer
/// can reach at all. Positions are CAFE centres along the cable, m.
#include <vector>

#include "cafes/planner/motion/scenario.hpp"

namespace cafes::control {

/// The positions nearest (least squares) to the scenario's start positions at which every
/// pair of neighbours is at least Scenario::required_distance_m apart, the `fixed` CAFEs
/// (lost: they cannot be moved) left where they are; each result then held in its CAFE's
/// zone. Measured positions of CAFEs stopped at the gap limit come within measurement noise
/// (a knot jump, sensor noise) of it from either side; the planner needs a start that keeps
/// the rule. Positions that keep it are returned unchanged.
std::vector<double> feasible_start(const Scenario& scenario, const std::vector<bool>& fixed);

/// Whether CAFEs that are not `lost` can take every place of `task` (every phase of a carry
/// or a mirror): its named members, or, without named members, some block of crew-many
/// neighbours, each place inside its member's reach (zones, travel range and the bodies and
/// gaps of its neighbours, a lost CAFE pinned by its zone).
bool reachable(const Scenario& scenario, const TaskSpec& task, const std::vector<bool>& lost);

}  // namespace cafes::control
