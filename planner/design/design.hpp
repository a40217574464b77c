#pragma once
/// `cafes design`: size a CAFE installation for a greenhouse (docs/deployment.md).
///
/// Pipeline:
///  1. Geometry (planner/design/coverage.hpp, CGAL): beds minus obstacles; the fewest lines
///     whose reach covers them (exact greedy interval cover); each line's share of the
///     bed area (nearest line) and so its daily tasks.
///  2. Per line and CAFE count N (integer, enumerated from the throughput minimum):
///     a. continuous relaxation with Ipopt: variables pretension T and span s between
///        supports (supports = L/s − 1), worst-case taut-string sag, tension, anchor
///        and clamp constraints, cost = CAFEs + supports + anchors by load + fixed + cable;
///     b. snap: for support counts around L/s*, the support set at posts with the
///        smallest longest span (greedy farthest-post), re-solved by Ipopt in T alone;
///     c. each snapped design is re-checked with the elastic sag model (self-weight,
///        stretch) at the analytic worst placement; the elastic ÷ taut ratios κ feed back
///        into the NLP until they settle; the chosen design is searched once more for a
///        worse placement by NLopt (COBYLA) and re-solved if one is found.
///  3. The cheapest feasible candidate per line; the trade-off table keeps all.
///
/// Code: the layouts, placements and taut-string moments in pipeline/layout.*, the
/// candidate evaluation (2a–c) in pipeline/candidate.*, the orchestration (1, 3) in
/// design.cpp.
///
/// Nothing is relaxed silently: a design that cannot meet a limit is returned with
/// feasible = false and the constraint that fails; an Ipopt failure that is not an
/// infeasibility is reported with Ipopt's status.
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cafes/planner/design/coverage.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "cafes/planner/design/throughput.hpp"

namespace cafes {

/// One constraint of the final design.
struct DesignConstraint {
  std::string name;     ///< "line[2].worst_sag", "line[0].throughput", ...
  std::string unit;     ///< unit of value and limit ("m", "N", "s")
  double value = 0;     ///< at the design, verified with the elastic model where it applies
  double limit = 0;     ///< upper limit
  double slack = 0;     ///< limit − value (≥ 0 when met)
  bool binding = false; ///< active at the optimum (slack ≈ 0 or positive multiplier)
  /// Ipopt's multiplier λ of this constraint in the final (snapped) NLP: the cost saved
  /// per unit the limit is relaxed, in cost units per `unit` (per m for sag: divide by
  /// 1000 for per mm). ≥ 0. nullopt for constraints on integers (throughput).
  std::optional<double> multiplier;
};

/// A candidate of the enumeration (one row of the trade-off table).
struct TradeOffRow {
  int cafes = 0;
  int supports = 0;
  double max_span_m = 0;
  double pretension_N = 0;      ///< per cable
  double worst_sag_m = 0;       ///< elastic, analytic worst placement
  double cost = 0;
  bool feasible = false;
  std::string status;           ///< "feasible", "infeasible: <constraint>" or the Ipopt status
};

struct LineDesign {
  double y_m = 0;
  std::vector<double> supports_m;
  double pretension_N = 0;           ///< per cable
  int cafes = 0;
  double worst_sag_m = 0;            ///< elastic model, worst placement found (NLopt), m
  double max_tension_per_cable_N = 0; ///< per cable, elastic model, max over the checked placements
  double anchor_load_total_N = 0;    ///< one end anchor, all cables, elastic model
  double clamp_required_N = 0;       ///< force a clamp must transmit on the steepest cable slope
  double clamp_holding_N = 0;        ///< μ·F_c
  std::vector<double> worst_placement_m;     ///< CAFE centres of the worst case (NLopt)
  std::vector<double> analytic_placement_m;  ///< the taut-string worst case (packed train)
  double analytic_elastic_sag_m = 0;  ///< elastic sag at the analytic placement, m
  double taut_worst_sag_m = 0;        ///< taut-string sag at the analytic placement, m
  double kappa_sag = 1, kappa_tension = 1;   ///< elastic ÷ taut calibration at the design
  // Work
  double area_m2 = 0;                 ///< bed area the line serves, m²
  double tasks_per_day = 0;
  double work_time_per_cafe_s = 0;    ///< tasks, clamp switches and travel, per CAFE per day
  double min_cafes = 0;               ///< closed-form throughput minimum (a whole number; may exceed what fits)
  /// The representative day planned by the motion planner on this design (throughput.hpp);
  /// its makespan is the throughput constraint's value.
  DayPlan day;
  int cafes_added = 0;                ///< CAFEs added beyond the closed-form choice because the day missed the shift
  // Cost (cost units)
  double cost = 0, cost_cafes = 0, cost_supports = 0, cost_anchors = 0, cost_fixed = 0, cost_cable = 0;
  std::vector<DesignConstraint> constraints;
  std::vector<TradeOffRow> trade_off;
  // Solver details
  std::string ipopt_status;           ///< of the final NLP of this line
  int ipopt_iterations = 0;
  std::string nlopt_result;           ///< of the worst-placement search
  int nlopt_evaluations = 0;
  /// Worst-case sag profile (taut string scaled by κ, dense) and the elastic nodes.
  std::vector<std::pair<double, double>> profile_m;         ///< (x, sag)
  std::vector<std::pair<double, double>> elastic_nodes_m;   ///< (x, sag)
  /// The elastic model's cable between its nodes (sag_profile: self-weight bulge), dense.
  std::vector<std::pair<double, double>> elastic_profile_m; ///< (x, sag)
};

/// Bed area no line reaches because no line may cross a `line` obstacle.
struct CoverageLoss {
  std::string bed;                     ///< the bed's id
  std::vector<std::string> obstacles;  ///< the `line` obstacles that keep the lines out
  double area_m2 = 0;                  ///< of the bed (minus obstacles) no line reaches
  double y_from_m = 0, y_to_m = 0;     ///< the band of y no line reaches, m (clipped to the house)
};

struct DesignResult {
  std::string name;
  bool feasible = false;
  std::string failed_constraint;   ///< when infeasible: "worst_sag", "max_tension_per_cable", "throughput", ...
  std::string reason;              ///< human-readable, with the numbers
  int failed_line = -1;
  Placement placement = Placement::worst;
  std::vector<LineDesign> lines;
  double bed_area_m2 = 0, covered_area_m2 = 0, coverage = 0;
  std::vector<CoverageLoss> lost_coverage;  ///< beds that lose coverage to `line` obstacles
  double cost = 0;
  std::vector<DesignConstraint> constraints;  ///< every line's, in line order
  // Solver totals
  int ipopt_solves = 0, ipopt_failures = 0, nlopt_evaluations = 0;
  std::string ipopt_status;        ///< "Solve_Succeeded" when every final NLP succeeded, else the first failure
  // Geometry for drawing
  std::vector<PlanRegion> bed_regions, covered_regions;
  std::vector<std::vector<PlanPoint>> reach_regions;
};

/// Thrown when Ipopt fails on a problem that is not infeasible (carries Ipopt's status).
class SolverFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Designs the installation. Throws SolverFailure when Ipopt fails for a reason other
/// than infeasibility on every candidate of a line. `terminate` (empty: none) is the
/// caller's stop, polled between solves and by the planner of the representative days
/// (from several threads: it must be thread-safe and cheap); true, or a signal
/// (core/cancel.hpp), stops the design with Interrupted.
DesignResult design_greenhouse(const Greenhouse& house, const std::function<bool()>& terminate = {});

}  // namespace cafes
