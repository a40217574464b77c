#pragma once
/// Static sag of the rig's cables under point loads (CAFEs with payloads).
///
/// Frame: x along the cable from the left anchor (m); sag is the downward
/// displacement from the straight anchor-to-anchor line (m, positive down).
/// Loads are shared by the rig's `cables.count` parallel cables; tensions and forces
/// below are totals over all cables.
///
/// Two models (Rig::sag_model):
/// - paper: the paper's spring–mass chain, segment tension T = k·max(0, L − L′) + T_pre
///   with k = Rig::paper_stiffness_N_per_m(), equilibrium of every CAFE node, no
///   self-weight.
/// - elastic: segments EA/L₀ with pre-strain giving the pretension, cable self-weight
///   w = mass_per_m·g, node force balance by Newton with an analytic Jacobian.
/// Intermediate supports pin z = 0; each span carries only the loads inside it.
#include <vector>

#include "models/rig.hpp"

namespace cafes {

/// A point load on the line: a CAFE (plus its payload) at a position.
struct PointLoad {
  double position_m;  ///< along the cable from the left anchor, m, in (0, span)
  double mass_kg;     ///< CAFE mass plus payload, kg (>= 0)
};

struct SagResult {
  std::vector<double> sag_m;               ///< sag at each load, in the order given, m (down +)
  double max_sag_m = 0;                    ///< largest sag anywhere on the line (loads or between), m
  double max_sag_position_m = 0;           ///< where max_sag_m occurs, m
  /// Nodes left to right: anchors, supports and loads (coincident loads merged).
  std::vector<double> node_position_m;
  std::vector<double> node_sag_m;
  /// Tension of each segment between consecutive nodes (total over all cables), N;
  /// size node_position_m.size() − 1.
  std::vector<double> segment_tension_N;
  double max_tension_N = 0;                ///< largest segment tension (total), N
  double left_anchor_force_N = 0;          ///< magnitude of the force on the left anchor (total), N
  double right_anchor_force_N = 0;         ///< magnitude of the force on the right anchor (total), N
  double anchor_force_N = 0;               ///< max of the two, N
  int iterations = 0;                      ///< Newton iterations (0 for closed forms)
  bool converged = true;
};

/// Static sag with the rig's own model. Throws std::invalid_argument for loads
/// outside (0, span) or negative masses.
SagResult solve_sag(const Rig& rig, const std::vector<PointLoad>& loads);
/// The paper's spring–mass chain.
SagResult solve_sag_paper(const Rig& rig, const std::vector<PointLoad>& loads);
/// The elastic cable model with self-weight.
SagResult solve_sag_elastic(const Rig& rig, const std::vector<PointLoad>& loads);

/// Taut-string closed form (test oracle, analytic worst case): z(x) = M(x)/H with M
/// the bending moment of a simply supported beam over each span between supports
/// carrying the same loads and self-weight, H = count·pretension. Returns the sag at
/// `at_m` (m, down +).
double taut_string_sag(const Rig& rig, const std::vector<PointLoad>& loads, double at_m);

}  // namespace cafes
