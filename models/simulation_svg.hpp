#pragma once
/// The simulation chart (`cafes simulate --svg`): the vertical displacement z of every
/// CAFE (mm, up +, sag = −z) against time, min/max-decimated so long runs keep their
/// envelope; up to four CAFEs in one plot, more in one strip each (shared time axis, own
/// z scale). Clamp events in a lane per CAFE above its plot: a tick at every event's
/// effect time and its symbol where it has room (+ upper strand, − lower strand,
/// 0 stationary cable). Conventions in docs/charts.md.
#include <string>

namespace cafes {

struct DynamicsModel;
struct SimulationResult;

/// A stand-alone SVG document; `name` is the scenario's.
std::string simulation_svg(const std::string& name, const DynamicsModel& model, const SimulationResult& result);

}  // namespace cafes
