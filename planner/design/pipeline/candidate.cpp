// Candidate evaluation of the design pipeline (see candidate.hpp).
#include "cafes/planner/design/pipeline/candidate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cafes/core/format.hpp"
#include "cafes/models/clamp_force.hpp"

namespace cafes::design {

LineProblemData base_data(const House& h, int cafes) {
  const Greenhouse& g = *h.g;
  LineProblemData d;
  d.length_m = h.L;
  d.cables = g.cable.count;
  d.cafes = cafes;
  d.load_N = h.load_N;
  d.pitch_m = h.pitch;
  d.w_N_per_m = h.w_N_per_m;
  d.cost_fixed = cafes * g.cafe.cost + g.costs.line_fixed + g.cable.cost_per_m * h.L * g.cable.count;
  d.cost_support = g.costs.support;
  d.cost_anchor_per_N = 2 * g.costs.anchor_per_kN / 1000.0;
  d.max_sag_m = g.limits.max_sag_m;
  d.max_tension_N = g.cable.breaking_load_N / g.limits.safety_factor;
  d.max_anchor_N = g.limits.max_anchor_load_N;
  d.clamp_holding_N = h.holding_N;
  d.cafe_mass_kg = h.mass_kg;
  d.accel_mps2 = h.accel_mps2;
  return d;
}

std::pair<std::string, std::string> diagnose(const LineProblemData& d) {
  const double c = d.cables, M = d.fixed_moment_Nm, V = d.fixed_shear_N;
  const double T_sag = d.kappa_sag * M / (c * d.max_sag_m);
  auto t_for_total = [&](double Qmax) {  // largest T with κ_T·√(H² + V²) ≤ Qmax
    const double q = Qmax / d.kappa_tension;
    return q > V ? std::sqrt(q * q - V * V) / c : -std::numeric_limits<double>::infinity();
  };
  const double T_ten = t_for_total(d.max_tension_N * c);
  const double T_anc = t_for_total(d.max_anchor_N);
  double T_clamp = 0;
  const double r = (d.clamp_holding_N / d.cafe_mass_kg - d.accel_mps2) / kGravity_mps2;  // allowed sin(slope)
  if (r <= 0) {
    return {"clamp_holding", "the clamp holds " + fmt(d.clamp_holding_N) + " N but accelerating a CAFE of " +
                                 fmt(d.cafe_mass_kg) + " kg to strand speed needs " +
                                 fmt(d.cafe_mass_kg * d.accel_mps2) + " N even on a level cable"};
  }
  if (r < 1) T_clamp = V * std::sqrt(1 - r * r) / r / c;
  const double need = std::max(T_sag, T_clamp);
  const double allow = std::min(T_ten, T_anc);
  if (need <= allow) return {"", ""};
  const std::string cap = T_ten <= T_anc ? "max_tension_per_cable" : "anchor_load_total";
  const std::string cap_text = T_ten <= T_anc
                                   ? "the tension limit (breaking load / safety factor = " + fmt(d.max_tension_N) + " N per cable)"
                                   : "the anchor load limit (" + fmt(d.max_anchor_N) + " N)";
  if (T_sag >= T_clamp) {
    return {"worst_sag", "the sag limit " + fmt(d.max_sag_m * 1000) + " mm needs a pretension of " + fmt(T_sag) +
                             " N per cable but " + cap_text + " allows at most " + fmt(std::max(allow, 0.0)) + " N"};
  }
  return {"clamp_holding", "holding the CAFEs on the cable slope needs a pretension of " + fmt(T_clamp) +
                               " N per cable but " + cap_text + " allows at most " + fmt(std::max(allow, 0.0)) + " N"};
}

namespace {

/// What the elastic model says about a candidate at one pretension.
struct ElasticCheck {
  double pretension_N = 0;              ///< per cable
  std::vector<double> worst_positions;  ///< the placement that sags most of those checked
  SagResult worst;                      ///< the elastic solve there
  double analytic_sag_m = 0;            ///< elastic sag at the analytic (or even) placement
  double taut_sag_m = 0;                ///< taut-string worst (or even) sag
  double tension_N = 0;                 ///< largest cable tension, per cable
  double anchor_N = 0;                  ///< largest end-anchor force, all cables
  double kappa_sag = 1, kappa_tension = 1;  ///< elastic ÷ taut at this pretension
  bool searched = false;                ///< NLopt searched for a worse placement
  std::string nlopt_result;
  int nlopt_evaluations = 0;
};

/// The elastic checks of one candidate. The placements it checks are fixed, except the
/// worst one known, which every check may replace by a worse one.
class ElasticChecker {
 public:
  ElasticChecker(const House& h, const Layout& layout, int cafes, const LineProblemData& d,
                 std::vector<double> placement, std::vector<double> tension_placement)
      : h_(h), layout_(layout), cafes_(cafes), taut_moment_Nm_(d.fixed_moment_Nm), taut_shear_N_(d.fixed_shear_N),
        placement_(std::move(placement)), tension_placement_(std::move(tension_placement)), worst_(placement_) {}

  /// Pretension T per cable: sag at the analytic (or even) placement, at the best worse
  /// placement NLopt finds (when `search`) and at the worst known one; tension also with
  /// the train against an end.
  ElasticCheck check(double T, bool search) {
    ElasticCheck e;
    e.pretension_N = T;
    const double H = h_.g->cable.count * T;
    const Rig rig = line_rig(*h_.g, T, layout_.supports_m);
    const SagResult e_an = solve_sag_elastic(rig, loads_at(h_, placement_));
    const SagResult e_ten = solve_sag_elastic(rig, loads_at(h_, tension_placement_));
    e.worst = e_an;
    e.worst_positions = placement_;
    if (worst_ != placement_) {
      const SagResult e_k = solve_sag_elastic(rig, loads_at(h_, worst_));
      if (e_k.max_sag_m > e.worst.max_sag_m) e.worst = e_k, e.worst_positions = worst_;
    }
    if (search) {
      auto sag_of = [&](const std::vector<double>& x) {
        return solve_sag_elastic(rig, loads_at(h_, normalise(h_, layout_, x))).max_sag_m;
      };
      const PlacementSearch ps = search_worst_placement(sag_of, h_.lo, h_.hi, h_.pitch, search_starts(), 300);
      e.searched = true;
      e.nlopt_result = ps.result;
      e.nlopt_evaluations = ps.evaluations;
      const std::vector<double> xs = normalise(h_, layout_, ps.positions_m);
      const SagResult e_s = solve_sag_elastic(rig, loads_at(h_, xs));
      if (e_s.max_sag_m > e.worst.max_sag_m) e.worst = e_s, e.worst_positions = xs;
    }
    e.analytic_sag_m = e_an.max_sag_m;
    e.taut_sag_m = taut_moment_Nm_ / H;
    const double t_max = std::max({e_an.max_tension_total_N, e_ten.max_tension_total_N, e.worst.max_tension_total_N});
    e.tension_N = t_max / h_.g->cable.count;
    e.anchor_N = std::max({e_an.anchor_load_total_N, e_ten.anchor_load_total_N, e.worst.anchor_load_total_N});
    e.kappa_sag = e.taut_sag_m > 0 ? e.worst.max_sag_m / e.taut_sag_m : 1.0;
    e.kappa_tension = t_max / std::hypot(H, taut_shear_N_);
    worst_ = e.worst_positions;
    return e;
  }

 private:
  /// NLopt starts: the analytic worst case, the even placement, the worst known and the
  /// packed train centred in each of the two longest spans.
  std::vector<std::vector<double>> search_starts() const {
    std::vector<std::vector<double>> starts = {placement_, normalise(h_, layout_, even_placement(h_, cafes_))};
    if (worst_ != placement_) starts.push_back(worst_);
    const std::vector<double>& b = layout_.bounds_m;
    std::vector<std::size_t> order(b.size() - 1);
    for (std::size_t s = 0; s < order.size(); ++s) order[s] = s;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t p, std::size_t q) { return b[p + 1] - b[p] > b[q + 1] - b[q]; });
    for (std::size_t k = 0; k < std::min<std::size_t>(2, order.size()); ++k) {
      const double mid = (b[order[k]] + b[order[k] + 1]) / 2;
      std::vector<double> x;
      for (int i = 0; i < cafes_; ++i) x.push_back(mid + (i - (cafes_ - 1) / 2.0) * h_.pitch);
      starts.push_back(normalise(h_, layout_, x));
    }
    return starts;
  }

  const House& h_;
  const Layout& layout_;
  int cafes_;
  double taut_moment_Nm_, taut_shear_N_;
  std::vector<double> placement_, tension_placement_;
  std::vector<double> worst_;  ///< the worst placement known so far
};

/// Records a check in the candidate.
void record(Candidate& cand, const ElasticCheck& e) {
  cand.pretension_N = e.pretension_N;
  cand.sag_positions = e.worst_positions;
  cand.worst_elastic = e.worst;
  cand.elastic_sag_m = e.worst.max_sag_m;
  cand.analytic_elastic_sag_m = e.analytic_sag_m;
  cand.taut_sag_m = e.taut_sag_m;
  cand.elastic_tension_N = e.tension_N;
  cand.elastic_anchor_N = e.anchor_N;
  if (e.searched) cand.nlopt_result = e.nlopt_result;
  cand.nlopt_evaluations += e.nlopt_evaluations;
}

bool within_limits(const Candidate& cand, const LineProblemData& d) {
  return cand.elastic_sag_m <= d.max_sag_m && cand.elastic_tension_N <= d.max_tension_N &&
         cand.elastic_anchor_N <= d.max_anchor_N;
}

/// Ipopt meets its constraints to its tolerances (it relaxes bounds by 1e-8 relative):
/// scales the pretension until the elastic check holds exactly. True when it does.
bool polish(Candidate& cand, ElasticChecker& checker, const LineProblemData& d) {
  for (int p = 0; p < 8 && !within_limits(cand, d); ++p) {
    double T = cand.pretension_N;
    if (cand.elastic_sag_m > d.max_sag_m) {
      T *= cand.elastic_sag_m / d.max_sag_m * (1 + 1e-9);
    } else {
      T *= std::min(d.max_tension_N / cand.elastic_tension_N, d.max_anchor_N / cand.elastic_anchor_N) * (1 - 1e-9);
    }
    record(cand, checker.check(T, false));
  }
  return within_limits(cand, d);
}

/// The fixed-layout NLP data and the placement its taut-string worst case stands for.
LineProblemData fixed_layout_data(const House& h, int cafes, const Layout& layout, std::vector<double>& placement) {
  LineProblemData d = base_data(h, cafes);
  d.relaxed = false;
  d.fixed_supports = static_cast<int>(layout.supports_m.size());
  if (h.g->placement == Placement::even) {
    placement = normalise(h, layout, even_placement(h, cafes));
    d.fixed_moment_Nm = layout_moment(h, layout, placement);
    d.fixed_shear_N = layout_shear(h, layout, placement);
  } else {
    placement = analytic_placement(h, layout, cafes);
    for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
      const double S = layout.bounds_m[s + 1] - layout.bounds_m[s];
      d.fixed_moment_Nm = std::max(d.fixed_moment_Nm, worst_train_moment(S, cafes, h.load_N, h.pitch, h.w_N_per_m).moment_Nm);
      d.fixed_shear_N = std::max(d.fixed_shear_N, worst_end_shear(S, cafes, h.load_N, h.pitch, h.w_N_per_m));
    }
  }
  return d;
}

}  // namespace

Candidate evaluate(const House& h, int cafes, const Layout& layout, bool search, bool confirm_infeasible) {
  Candidate cand;
  cand.cafes = cafes;
  cand.layout = layout;
  const bool even = h.g->placement == Placement::even;
  std::vector<double> placement;
  LineProblemData d = fixed_layout_data(h, cafes, layout, placement);
  cand.analytic_positions = placement;
  std::vector<double> ten_placement = even ? placement : tension_placement(h, layout, cafes);
  ElasticChecker checker(h, layout, cafes, d, placement, std::move(ten_placement));

  // Warm start of the calibration: the elastic ratios at the taut-string pretension
  // that meets the sag limit (κ depends only weakly on the pretension).
  if (const double T0 = d.fixed_moment_Nm / (h.g->cable.count * d.max_sag_m); T0 > 0) {
    const ElasticCheck e = checker.check(T0, false);
    record(cand, e);
    d.kappa_sag = e.kappa_sag;
    d.kappa_tension = e.kappa_tension;
  }
  bool searched = false;
  for (int iter = 0; iter < 12; ++iter) {
    cand.data = d;
    // With the layout fixed the constraints are monotone in the pretension, so the
    // closed form decides feasibility exactly; Ipopt confirms it for the reported failure.
    const auto [failed, reason] = diagnose(d);
    if (!failed.empty()) {
      cand.failed = failed;
      cand.reason = reason;
      cand.status = "infeasible: " + failed;
      if (confirm_infeasible) {
        cand.nlp = solve_with_ipopt(LineProblem(d));
        ++cand.ipopt_solves;
        cand.status += " (Ipopt: " + cand.nlp.status + ")";
      }
      return cand;
    }
    cand.nlp = solve_with_ipopt(LineProblem(d));
    ++cand.ipopt_solves;
    if (!cand.nlp.ok) {
      cand.solver_failure = true;
      cand.status = cand.nlp.status;
      cand.reason = "Ipopt returned " + cand.nlp.status + " on a problem with a feasible point";
      return cand;
    }
    // The NLopt search runs once the calibration has settled without it (it only
    // ever raises κ_sag), then the loop settles again with its placement included.
    const bool search_now = search && !even && !searched && iter > 0;
    const ElasticCheck e = checker.check(cand.nlp.x[0] * 1000.0, search_now);
    record(cand, e);
    searched = searched || search_now;
    cand.cost = cand.nlp.f;
    const bool settled = std::abs(e.kappa_sag - d.kappa_sag) <= 1e-7 * d.kappa_sag &&
                         std::abs(e.kappa_tension - d.kappa_tension) <= 1e-7 * d.kappa_tension;
    d.kappa_sag = e.kappa_sag;
    d.kappa_tension = e.kappa_tension;
    if ((settled || iter >= 8) && (searched || !search || even)) {
      if (!polish(cand, checker, d)) break;
      std::vector<double> x = cand.nlp.x;
      x[0] = cand.pretension_N / 1000.0;
      cand.cost = LineProblem(cand.data).f(x.data());
      cand.feasible = true;
      cand.status = "feasible";
      return cand;
    }
  }
  cand.status = "infeasible: the elastic check did not settle";
  cand.failed = "worst_sag";
  cand.reason = "the elastic-model calibration did not reach a fixed point within the sag limit";
  return cand;
}

std::vector<std::size_t> snap_neighbourhood(const std::vector<Layout>& layouts, double span_m) {
  std::size_t i = 0;
  while (i + 1 < layouts.size() && layouts[i + 1].max_span_m >= span_m - 1e-9) ++i;
  // layouts[i] is the last with max span >= span_m: the neighbours on both sides.
  std::vector<std::size_t> out;
  for (std::size_t k = (i >= 1 ? i - 1 : 0); k <= std::min(layouts.size() - 1, i + 2); ++k) out.push_back(k);
  return out;
}

CountResult design_count(const House& h, int cafes) {
  CountResult out;
  std::vector<std::size_t> picks;
  if (h.g->placement == Placement::even || h.layouts.size() <= 3) {
    for (std::size_t k = 0; k < h.layouts.size(); ++k) picks.push_back(k);
  } else {
    LineProblemData d = base_data(h, cafes);
    d.relaxed = true;
    d.span_min_m = h.layouts.back().max_span_m;
    d.span_max_m = h.L;
    const NlpResult r = solve_with_ipopt(LineProblem(d));
    ++out.ipopt_solves;
    out.relaxed_status = r.status;
    if (r.ok) {
      out.relaxed_span_m = r.x[1];
      out.relaxed_cost = r.f;
      picks = snap_neighbourhood(h.layouts, r.x[1]);
    } else {
      // No span meets the limits in the relaxation: the most supported layouts tell why.
      picks = snap_neighbourhood(h.layouts, h.layouts.back().max_span_m);
    }
  }
  for (std::size_t k : picks) {
    out.candidates.push_back(evaluate(h, cafes, h.layouts[k], false));
    out.ipopt_solves += out.candidates.back().ipopt_solves;
  }
  return out;
}

}  // namespace cafes::design
