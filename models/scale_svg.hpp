#pragma once
/// The scalability chart (`cafes scale --svg`): one panel per CAFE count with the
/// largest sag against the pretension per cable (one curve per span, the sag limit as
/// a dashed line, every panel on the same axes, curves clipped at 5× the limit), and a
/// panel with the pretension needed for the limit against the span (one line per CAFE
/// count, the breaking load when the rig gives one). Conventions in docs/charts.md.
#include <string>

namespace cafes {

struct Rig;
struct ScaleStudy;

/// A stand-alone SVG document.
std::string scale_svg(const Rig& rig, const ScaleStudy& study);

}  // namespace cafes
