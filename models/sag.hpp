#pragma once
/// Static sag of the rig's cables under point loads (CAFEs with payloads).
///
/// Frame: x along the cable from the left anchor (m); sag is the vertical downward
/// displacement from the straight anchor-to-anchor line (m, positive down). On an
/// inclined rig (Rig::incline_rad = θ) the models work in the chord frame: positions
/// are measured along the chord, gravity has the components g·cos θ across the chord
/// and g·sin θ along it, and the reported sag is the vertical distance below the
/// chord (perpendicular deflection / cos θ).
///
/// Loads are shared by the rig's `cables.count` identical parallel cables; tensions
/// and forces below are totals over all cables (divide by count for one cable).
/// g = kGravity_mps2 = 9.81 m/s².
///
/// Two models (Rig::sag_model):
/// - paper: the paper's spring–mass chain. Per cable, segment tension
///   T = k·max(0, L − L′) + T_pre with k = Rig::paper_stiffness_N_per_m() (the same k
///   for every segment, as the paper assumes), L the current segment length and
///   L′ = the straight (unloaded) segment length. CAFE nodes keep their x; the
///   vertical equilibrium of every node is solved by Newton with the analytic
///   tridiagonal Jacobian. No cable self-weight.
/// - elastic: each segment is an elastic cable EA/L₀, tension-only, with the
///   unstretched length L₀ = L′/(1 + T_pre/EA) so that the straight cable carries
///   the pretension; cable self-weight w = mass_per_m·g (per metre of installed
///   cable) lumped half to each end of a segment (exact for the sag at the nodes of
///   a taut cable) with extra cable nodes so that no segment is longer than 1/16 of
///   its span (captures the stretch from the cable's own sag); between nodes the
///   parabolic bulge w·l²/(8T) is added when looking for the largest sag. CAFEs are
///   attached at material points of the cable (their position in the straight,
///   pretensioned state); every node moves in x and z and the 2-D force balance is
///   solved by Newton with the analytic block-tridiagonal stiffness matrix and an
///   energy line search, starting from the taut-string solution.
///
/// Intermediate supports (Rig::supports_m) pin the cable (x and z) : each span between
/// anchors/supports is solved on its own and carries only the loads inside it. A load
/// exactly at a support is carried by the support (sag 0).
///
/// The solvers allocate O(1) vectors per call (no allocation per Newton iteration);
/// 1,000 CAFEs on a 200 m line solve in well under a millisecond (bench/bench_sag).
#include <utility>
#include <vector>

#include "cafes/models/rig.hpp"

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
  /// Nodes left to right: anchors, supports and loads (loads closer than 1 µm merged).
  std::vector<double> node_position_m;     ///< along the cable, m (straight-state position)
  std::vector<double> node_sag_m;          ///< sag of each node, m (down +; 0 at anchors and supports)
  /// Tension of each segment between consecutive nodes (total over all cables), N;
  /// size node_position_m.size() − 1. With self-weight the tension varies along a
  /// segment; this is its largest value.
  std::vector<double> segment_tension_total_N;
  double max_tension_total_N = 0;                ///< largest segment tension (total), N
  double left_anchor_load_total_N = 0;          ///< magnitude of the force on the left anchor (total), N
  double right_anchor_load_total_N = 0;         ///< magnitude of the force on the right anchor (total), N
  double anchor_load_total_N = 0;               ///< max of the two, N
  /// Magnitude of the net force on each intermediate support (order of supports_m), N.
  std::vector<double> support_load_total_N;
  int iterations = 0;                      ///< Newton iterations, summed over spans (0 for closed forms)
  bool converged = true;                   ///< every span met the tolerance
  double max_residual_N = 0;               ///< largest node force imbalance at the end, N
};

/// Static sag with the rig's own model. Throws std::invalid_argument for loads
/// outside (0, span), non-finite values or negative masses.
SagResult solve_sag(const Rig& rig, const std::vector<PointLoad>& loads);
/// The paper's spring–mass chain.
SagResult solve_sag_paper(const Rig& rig, const std::vector<PointLoad>& loads);
/// The elastic cable model with self-weight.
SagResult solve_sag_elastic(const Rig& rig, const std::vector<PointLoad>& loads);

/// The cable's shape as the model computes it, for drawing: every node of `result`
/// (anchors, supports, loads) and, between neighbouring nodes, the chord plus the
/// parabolic bulge of the cable's own weight, 4·β·t·(1 − t) with β = w·l²/(8·T)
/// (w = count·mass_per_m·g, l the node spacing, T the segment's tension) — the elastic
/// model's sag between its nodes. The paper model has no self-weight: its segments are
/// straight. `per_segment` points per segment; (x along the chord, sag down +), m.
std::vector<std::pair<double, double>> sag_profile(const Rig& rig, const SagResult& result, int per_segment = 24);

/// Taut-string closed form (test oracle, analytic worst case): z(x) = M(x)/H with M
/// the bending moment of a simply supported beam over each span between supports
/// carrying the same loads and self-weight, H = count·pretension. Returns the sag at
/// `at_m` (m, down +; 0 at anchors and supports, and outside the span).
double taut_string_sag(const Rig& rig, const std::vector<PointLoad>& loads, double at_m);
/// The same with an explicit total horizontal tension H (N, > 0), e.g. the tension a
/// solver found.
double taut_string_sag(const Rig& rig, const std::vector<PointLoad>& loads, double at_m, double tension_N);

}  // namespace cafes
