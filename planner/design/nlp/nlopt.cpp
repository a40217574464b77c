// Derivative-free search for the CAFE placement that makes a line sag most (NLopt).
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>

#include "cafes/core/error.hpp"
#include "cafes/planner/design/nlp/solvers.hpp"

namespace cafes::design {

namespace {

struct SearchContext {
  const std::function<double(const std::vector<double>&)>* sag;
  double lo, hi;
  int evaluations = 0;
  std::vector<double> positions;
};

/// Variables (first, gap_1, ..., gap_{n-1}) to positions, clamped into [lo, hi] (COBYLA
/// may step slightly outside its constraints).
void to_positions(const std::vector<double>& v, SearchContext& c) {
  c.positions.resize(v.size());
  double x = v[0];
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) x += v[i];
    c.positions[i] = std::clamp(x, c.lo, c.hi);
  }
}

double objective(const std::vector<double>& v, std::vector<double>& grad, void* data) {
  (void)grad;  // derivative-free
  auto& c = *static_cast<SearchContext*>(data);
  to_positions(v, c);
  ++c.evaluations;
  return (*c.sag)(c.positions);
}

/// first + Σ gaps − hi ≤ 0: the last CAFE stays inside the travel.
double last_inside(const std::vector<double>& v, std::vector<double>& grad, void* data) {
  (void)grad;
  const auto& c = *static_cast<SearchContext*>(data);
  double x = 0;
  for (double e : v) x += e;
  return x - c.hi;
}

const char* result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "SUCCESS";
    case nlopt::STOPVAL_REACHED: return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED: return "FTOL_REACHED";
    case nlopt::XTOL_REACHED: return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED: return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED: return "MAXTIME_REACHED";
    case nlopt::FAILURE: return "FAILURE";
    case nlopt::INVALID_ARGS: return "INVALID_ARGS";
    case nlopt::OUT_OF_MEMORY: return "OUT_OF_MEMORY";
    case nlopt::ROUNDOFF_LIMITED: return "ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP: return "FORCED_STOP";
  }
  return "UNKNOWN";
}

}  // namespace

PlacementSearch search_worst_placement(const std::function<double(const std::vector<double>&)>& sag, double lo_m,
                                       double hi_m, double pitch_m, const std::vector<std::vector<double>>& starts,
                                       int max_evaluations) {
  CAFES_REQUIRE(!starts.empty() && lo_m < hi_m && pitch_m >= 0, lo_m << ".." << hi_m << ", pitch " << pitch_m);
  const std::size_t n = starts.front().size();
  CAFES_REQUIRE(n >= 1, "no CAFEs");
  PlacementSearch best;
  best.sag_m = -1;
  SearchContext ctx{&sag, lo_m, hi_m};
  for (const auto& start : starts) {
    CAFES_REQUIRE(start.size() == n, "start size " << start.size() << " vs " << n);
    std::vector<double> v(n), lb(n), ub(n), step(n);
    v[0] = start[0];
    lb[0] = lo_m, ub[0] = hi_m, step[0] = std::max((hi_m - lo_m) / 50, 1e-3);
    for (std::size_t i = 1; i < n; ++i) {
      v[i] = start[i] - start[i - 1];
      lb[i] = pitch_m, ub[i] = hi_m - lo_m, step[i] = std::max(pitch_m, 1e-3);
    }
    for (std::size_t i = 0; i < n; ++i) v[i] = std::clamp(v[i], lb[i], ub[i]);
    nlopt::opt opt(nlopt::LN_COBYLA, static_cast<unsigned>(n));
    opt.set_lower_bounds(lb);
    opt.set_upper_bounds(ub);
    opt.set_max_objective(objective, &ctx);
    if (n > 1) opt.add_inequality_constraint(last_inside, &ctx, 1e-9);
    opt.set_initial_step(step);
    opt.set_xtol_abs(1e-5);  // 10 µm in position
    opt.set_maxeval(max_evaluations);
    double value = 0;
    nlopt::result r;
    try {
      r = opt.optimize(v, value);
    } catch (const nlopt::roundoff_limited&) {
      r = nlopt::ROUNDOFF_LIMITED;
    }
    // Re-evaluate at the returned point (clamped) so the value matches the positions.
    to_positions(v, ctx);
    const double s = sag(ctx.positions);
    if (s > best.sag_m) {
      best.sag_m = s;
      best.positions_m = ctx.positions;
      best.result = result_name(r);
    }
  }
  best.evaluations = ctx.evaluations;
  return best;
}

}  // namespace cafes::design
