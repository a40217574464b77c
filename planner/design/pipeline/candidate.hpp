#pragma once
/// Step 2 of the design pipeline (internal): one candidate — a CAFE count on a support
/// layout — solved by Ipopt in the pretension and checked with the elastic sag model,
/// and the candidates of one CAFE count around the continuous relaxation's span.
#include <limits>
#include <string>
#include <vector>

#include "cafes/models/sag.hpp"
#include "cafes/planner/design/nlp/model.hpp"
#include "cafes/planner/design/nlp/solvers.hpp"
#include "cafes/planner/design/pipeline/layout.hpp"

namespace cafes::design {

/// One candidate (CAFE count, support layout) solved and checked.
struct Candidate {
  int cafes = 0;
  Layout layout;
  bool feasible = false;
  std::string status;          ///< "feasible" | "infeasible: <c>" | Ipopt status
  std::string failed;          ///< constraint name when infeasible
  std::string reason;
  bool solver_failure = false;
  NlpResult nlp;
  LineProblemData data;
  double pretension_N = 0, cost = std::numeric_limits<double>::infinity();
  std::vector<double> sag_positions;   ///< where the sag check was made (analytic/even/NLopt)
  std::vector<double> analytic_positions;
  double elastic_sag_m = 0, analytic_elastic_sag_m = 0, taut_sag_m = 0;
  double elastic_tension_N = 0, elastic_anchor_N = 0;  ///< per cable; one anchor, all cables
  SagResult worst_elastic;
  std::string nlopt_result;
  int nlopt_evaluations = 0;
  int ipopt_solves = 0;
};

/// The NLP data of `cafes` CAFEs on a line of the house (costs, limits, loads).
LineProblemData base_data(const House& h, int cafes);

/// Closed-form feasibility of a fixed layout in the pretension T (per cable): the sag
/// and clamp limits ask for T ≥ something, tension and anchor limits allow T ≤
/// something. Returns the failing constraint and the reason, or "" when feasible.
std::pair<std::string, std::string> diagnose(const LineProblemData& d);

/// Solves and checks one (count, layout) candidate; `search` adds the NLopt search
/// for a worse placement than the analytic one; `confirm_infeasible` has Ipopt confirm
/// a failure the closed form found.
Candidate evaluate(const House& h, int cafes, const Layout& layout, bool search, bool confirm_infeasible = false);

/// Indices of the layouts to snap to around the relaxed span `span_m` (layouts are
/// ordered by longest span decreasing).
std::vector<std::size_t> snap_neighbourhood(const std::vector<Layout>& layouts, double span_m);

/// The candidates of one CAFE count: the layouts around the relaxed optimum's span
/// (every layout when there are few or the placement is even).
struct CountResult {
  std::vector<Candidate> candidates;
  std::string relaxed_status;
  double relaxed_span_m = 0, relaxed_cost = 0;
  int ipopt_solves = 0;
};

CountResult design_count(const House& h, int cafes);

}  // namespace cafes::design
