#pragma once
/// The space–time diagram of a schedule (`cafes plan --svg`): time (s) across,
/// position along the cable (m) up; one colour per CAFE; the line style shows the
/// clamp in effect (solid: upper strand, +v; dashed: lower strand, −v; thin: holding
/// the stationary cable); task dwells as bars the height of the CAFE's body, labelled
/// with the task id where there is room; zones as tinted bands; legend and axes.
#include <string>

namespace cafes {

struct Scenario;
struct Schedule;

/// A stand-alone SVG document.
std::string space_time_svg(const Scenario& scenario, const Schedule& schedule);

}  // namespace cafes
