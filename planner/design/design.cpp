// The design pipeline's orchestration: coverage → per line, the CAFE counts to try →
// their candidates (pipeline/candidate.hpp: Ipopt relaxation, snapping of supports to
// posts, Ipopt re-solve, elastic-model checks) → the cheapest feasible candidate,
// confirmed by the NLopt worst-placement search → the line's design and constraints.
#include "cafes/planner/design/design.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "cafes/core/cancel.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"
#include "cafes/core/parallel.hpp"
#include "cafes/planner/design/limits.hpp"
#include "cafes/planner/design/pipeline/candidate.hpp"
#include "cafes/planner/design/pipeline/layout.hpp"

namespace cafes {

using namespace design;

namespace {

/// The closed-form day of one line: tasks, total work time, the fewest CAFEs it needs.
/// Counts are doubles: a request beyond every limit must not overflow on the way to
/// being refused.
struct LineWork {
  double tasks_per_day = 0;
  double total_s = 0;   ///< tasks with their clamp switches, and each zone swept out and back, s
  double min_cafes = 1; ///< whole number, ≥ 1
};

LineWork closed_form_work(const House& h, double area_m2) {
  const Greenhouse& g = *h.g;
  LineWork w;
  w.tasks_per_day = g.work.tasks_per_m2_per_day * area_m2;
  const double task_s = g.work.task_duration_s + 2 * g.switch_time_s;  // stop: two clamp switches
  const double travel_s = 2 * (h.hi - h.lo) / g.speed_mps;           // each zone swept out and back
  w.total_s = w.tasks_per_day * task_s + travel_s;
  w.min_cafes = std::max(1.0, std::ceil(w.total_s / g.work.shift_s - 1e-9));
  return w;
}

/// The CAFE counts a line enumerates, or the throughput failure that rules every count
/// out. A count that fits on the line but exceeds the work limit is an InputError.
struct CountRange {
  int from = 0, to = 0;
  std::string failed, reason;
};

CountRange count_range(const House& h, const LineWork& work, std::size_t li) {
  const Greenhouse& g = *h.g;
  CountRange r;
  const double from = g.cafes_per_line ? *g.cafes_per_line : work.min_cafes;
  const std::string tasks = "the line's " + fmt(work.tasks_per_day) + " daily tasks need ";
  if (g.cafes_per_line && *g.cafes_per_line < work.min_cafes) {
    r.failed = "throughput";
    r.reason = tasks + fmt(work.min_cafes) + " CAFEs within the " + fmt(g.work.shift_s) +
               " s shift, but cafes_per_line is " + std::to_string(*g.cafes_per_line);
  } else if (from > h.n_fit) {
    r.failed = "throughput";
    r.reason = tasks + fmt(from) + " CAFEs within the shift, but only " + fmt(h.n_fit) + " fit on the " + fmt(h.L) +
               " m line";
  }
  if (!r.failed.empty()) return r;
  design_limits::check(from, design_limits::max_cafes_per_line, "cafes_per_line", "CAFEs",
                       g.name + ": line " + std::to_string(li) + " (" + tasks + fmt(from) + " CAFEs)");
  r.from = static_cast<int>(from);
  r.to = g.cafes_per_line ? r.from
                          : static_cast<int>(std::min({h.n_fit, design_limits::max_cafes_per_line,
                                                       work.min_cafes + g.max_extra_cafes}));
  return r;
}

TradeOffRow trade_off_row(const Candidate& c) {
  TradeOffRow row;
  row.cafes = c.cafes;
  row.supports = static_cast<int>(c.layout.supports_m.size());
  row.max_span_m = c.layout.max_span_m;
  row.pretension_N = c.pretension_N;
  row.worst_sag_m = c.elastic_sag_m;
  row.cost = c.feasible ? c.cost : 0;
  row.feasible = c.feasible;
  row.status = c.status;
  return row;
}

DesignConstraint make_constraint(const std::string& name, const std::string& unit, double value, double limit,
                                 std::optional<double> multiplier, double cost_scale) {
  DesignConstraint c;
  c.name = name;
  c.unit = unit;
  c.value = value;
  c.limit = limit;
  c.slack = limit - value;
  c.multiplier = multiplier;
  const bool tight = c.slack <= 1e-6 * std::abs(limit);
  const bool priced = multiplier && *multiplier * std::abs(limit) > 1e-7 * cost_scale;
  c.binding = tight || priced;
  return c;
}

/// The constraints of a line's chosen design, named "line[i].<constraint>".
std::vector<DesignConstraint> line_constraints(const House& h, const Candidate& c, const LineDesign& line,
                                               std::size_t li, double total_s) {
  const Greenhouse& g = *h.g;
  const std::string prefix = "line[" + std::to_string(li) + "].";
  const double scale = std::max(1.0, std::abs(c.cost));
  auto lam = [&](int k) { return std::max(0.0, c.nlp.lambda[k]); };
  std::vector<DesignConstraint> out;
  out.push_back(make_constraint(prefix + "worst_sag", "m", line.worst_sag_m, g.limits.max_sag_m, lam(kSag), scale));
  out.push_back(make_constraint(prefix + "max_tension_per_cable", "N", line.max_tension_per_cable_N,
                                c.data.max_tension_N, lam(kTension), scale));
  out.push_back(make_constraint(prefix + "anchor_load_total", "N", line.anchor_load_total_N, g.limits.max_anchor_load_N,
                                lam(kAnchor), scale));
  out.push_back(make_constraint(prefix + "clamp_holding", "N", line.clamp_required_N, h.holding_N, lam(kClamp), scale));
  // The planner's makespan of the representative day against the shift. Integer:
  // binding when one CAFE fewer would not finish the day (by the closed form, or the
  // planner missed the shift with one fewer).
  DesignConstraint t = make_constraint(prefix + "throughput", "s", line.day.makespan_s, g.work.shift_s,
                                       std::nullopt, scale);
  t.binding = c.cafes > 1 && (total_s / (c.cafes - 1) > g.work.shift_s || line.cafes_added > 0);
  out.push_back(t);
  return out;
}

/// Fills the line's design from its chosen candidate.
void fill_line(const House& h, const Candidate& c, std::size_t li, double total_s, LineDesign& line) {
  const Greenhouse& g = *h.g;
  line.supports_m = c.layout.supports_m;
  line.pretension_N = c.pretension_N;
  line.cafes = c.cafes;
  line.worst_sag_m = c.elastic_sag_m;
  line.max_tension_per_cable_N = c.elastic_tension_N;
  line.anchor_load_total_N = c.elastic_anchor_N;
  line.worst_placement_m = c.sag_positions;
  line.analytic_placement_m = c.analytic_positions;
  line.analytic_elastic_sag_m = c.analytic_elastic_sag_m;
  line.taut_worst_sag_m = c.taut_sag_m;
  line.kappa_sag = c.data.kappa_sag;
  line.kappa_tension = c.data.kappa_tension;
  line.work_time_per_cafe_s = total_s / c.cafes;
  line.cost = c.cost;
  line.cost_cafes = c.cafes * g.cafe.cost;
  line.cost_supports = static_cast<double>(c.layout.supports_m.size()) * g.costs.support;
  line.cost_cable = g.cable.cost_per_m * h.L * g.cable.count;
  line.cost_fixed = g.costs.line_fixed;
  line.cost_anchors = c.cost - line.cost_cafes - line.cost_supports - line.cost_cable - line.cost_fixed;
  line.ipopt_status = c.nlp.status;
  line.ipopt_iterations = c.nlp.iterations;
  line.nlopt_result = c.nlopt_result.empty() ? (g.placement == Placement::even ? "not used (even placement)" : "")
                                             : c.nlopt_result;
  line.nlopt_evaluations = c.nlopt_evaluations;
  std::vector<double> gv(kLineConstraints);
  LineProblem(c.data).g(c.nlp.x.data(), gv.data());
  line.clamp_required_N = gv[kClamp];
  line.constraints = line_constraints(h, c, line, li, total_s);

  // Worst-case profile: taut string × κ, dense, and the elastic nodes.
  const double H = g.cable.count * c.pretension_N;
  for (int k = 0; k <= 600; ++k) {
    const double x = h.L * k / 600.0;
    line.profile_m.emplace_back(x, c.data.kappa_sag * moment_at(h, c.layout, c.sag_positions, x) / H);
  }
  for (std::size_t k = 0; k < c.worst_elastic.node_position_m.size(); ++k) {
    line.elastic_nodes_m.emplace_back(c.worst_elastic.node_position_m[k], c.worst_elastic.node_sag_m[k]);
  }
  line.elastic_profile_m = sag_profile(line_rig(g, c.pretension_N, c.layout.supports_m), c.worst_elastic);
}

/// What stops a design: a signal (core/cancel.hpp) or the caller's terminate.
struct DesignStop {
  const std::function<bool()>& terminate;
  bool operator()() const { return interrupted() || (terminate && terminate()); }
  /// Throws Interrupted when the design must stop.
  void check() const { throw_if_interrupted(terminate, "design stopped by its terminate condition"); }
};

/// Runs the candidates of a house. The structure of a line depends only on its CAFE
/// count, so candidates are cached by count, and the confirmed finals by count and layout.
class Designer {
 public:
  Designer(const House& h, DesignResult& res, const DesignStop& stop) : h_(h), res_(res), stop_(stop) {}

  /// Every candidate of the counts [from, to] (the trade-off table's rows).
  std::vector<const Candidate*> rows(int from, int to) {
    std::vector<const Candidate*> out;
    for (int n = from; n <= to; ++n) {
      auto it = by_count_.find(n);
      if (it == by_count_.end()) {
        stop_.check();  // between solves
        it = by_count_.emplace(n, design_count(h_, n)).first;
        res_.ipopt_solves += it->second.ipopt_solves;
        for (const Candidate& c : it->second.candidates) res_.ipopt_failures += c.solver_failure ? 1 : 0;
      }
      for (const Candidate& c : it->second.candidates) out.push_back(&c);
    }
    return out;
  }

  /// The cheapest feasible row that stays feasible under the NLopt placement search.
  const Candidate* choose(const std::vector<const Candidate*>& rows) {
    std::vector<const Candidate*> order;
    for (const Candidate* c : rows) {
      if (c->feasible) order.push_back(c);
    }
    std::stable_sort(order.begin(), order.end(), [](const Candidate* a, const Candidate* b) { return a->cost < b->cost; });
    for (const Candidate* c : order) {
      const auto key = c->cafes * 100000 + static_cast<int>(c->layout.supports_m.size());
      auto it = final_by_key_.find(key);
      if (it == final_by_key_.end()) {
        stop_.check();
        it = final_by_key_.emplace(key, evaluate(h_, c->cafes, c->layout, h_.g->placement == Placement::worst)).first;
        res_.ipopt_solves += it->second.ipopt_solves;
      }
      res_.nlopt_evaluations += it->second.nlopt_evaluations;
      if (it->second.feasible) return &it->second;
    }
    return nullptr;
  }

  /// Records why no row of line `li` is feasible: the most favourable candidate's
  /// failure (most supports, fewest CAFEs), confirmed by Ipopt. Throws SolverFailure
  /// when Ipopt failed on a row that might have been feasible.
  void explain_failure(std::size_t li, const std::vector<const Candidate*>& rows) {
    res_.feasible = false;
    const Candidate* why = nullptr;
    for (const Candidate* c : rows) {
      if (!why || c->cafes < why->cafes ||
          (c->cafes == why->cafes && c->layout.supports_m.size() > why->layout.supports_m.size())) {
        why = c;
      }
    }
    for (const Candidate* c : rows) {
      if (c->solver_failure) {
        throw SolverFailure("line " + std::to_string(li) + ", " + std::to_string(c->cafes) + " CAFEs, " +
                            std::to_string(c->layout.supports_m.size()) + " supports: Ipopt returned " + c->status);
      }
    }
    if (res_.failed_constraint.empty()) {
      res_.failed_constraint = why ? why->failed : "worst_sag";
      res_.reason = why ? why->reason : "no candidate";
      if (why) {
        res_.reason += " (" + std::to_string(why->cafes) + " CAFEs, " + std::to_string(why->layout.supports_m.size()) +
                       " supports, longest span " + fmt(why->layout.max_span_m) + " m)";
      }
      res_.failed_line = static_cast<int>(li);
    }
    if (why) {
      const Candidate confirmed_failure = evaluate(h_, why->cafes, why->layout, false, true);
      res_.ipopt_solves += confirmed_failure.ipopt_solves;
      res_.ipopt_status = confirmed_failure.nlp.status;
      res_.reason += "; Ipopt: " + confirmed_failure.nlp.status;
    }
  }

 private:
  const House& h_;
  DesignResult& res_;
  const DesignStop& stop_;
  std::map<int, CountResult> by_count_;
  std::map<int, Candidate> final_by_key_;
};

/// Records a failure that rules out every count of line `li` (the first one reported).
void fail_line(DesignResult& res, std::size_t li, const std::string& failed, const std::string& reason) {
  res.feasible = false;
  if (!res.failed_constraint.empty()) return;
  res.failed_constraint = failed;
  res.reason = reason;
  res.failed_line = static_cast<int>(li);
}

/// A line on its way through the pipeline.
struct LineState {
  LineWork work;
  CountRange range;
  const Candidate* chosen = nullptr;   ///< the current structural choice
  int first_cafes = 0;                 ///< the count chosen before the planner had its say
  std::vector<LineTask> day;           ///< its representative day
  std::uint64_t seed = 0;              ///< of the day
  DayPlan planned;                     ///< the day planned with the chosen count
  std::map<int, DayPlan> missed;       ///< counts whose day missed the shift
  bool done = false;                   ///< failed, or its day fits
};


}  // namespace

DesignResult design_greenhouse(const Greenhouse& g, const std::function<bool()>& terminate) {
  const DesignStop stop{terminate};
  DesignResult res;
  res.name = g.name;
  res.placement = g.placement;
  const House h = make_house(g);

  // 1. Geometry.
  BedGeometry geo(g);
  std::vector<double> lines_y = g.lines_y_m;
  const std::vector<LineBan> bans = line_bans(g);
  if (lines_y.empty()) {
    // Lines stay inside the house and out of every `line` obstacle's band.
    std::vector<std::pair<double, double>> closed = {{-INFINITY, 0.0}, {g.width_m, INFINITY}};
    for (const LineBan& b : bans) closed.emplace_back(b.lo_m, b.hi_m);
    lines_y = place_lines(geo.y_extents(), g.cafe.reach_m, closed, static_cast<std::size_t>(design_limits::max_lines));
    if (static_cast<double>(lines_y.size()) > design_limits::max_lines) {
      throw InputError((g.source.empty() ? "" : g.source + ": ") + "$.cafe.reach_m",
                       "with a reach of " + fmt(g.cafe.reach_m) + " m the beds need more than " +
                           fmt(design_limits::max_lines) + " lines, the limit design.lines (docs/limits.md)");
    }
  }
  const CoverageResult cov = geo.coverage(lines_y, g.cafe.reach_m, h.lo, h.hi);
  res.bed_area_m2 = cov.bed_area_m2;
  res.covered_area_m2 = cov.covered_area_m2;
  res.coverage = cov.fraction;
  // What the bans cost: the bed area no allowed line position reaches (a ban at the
  // house's edge reaches on to the outside, where no line may stand either).
  for (const LineBan& b : bans) {
    const auto band = unreachable_band(b.lo_m <= 0 ? -INFINITY : b.lo_m, b.hi_m >= g.width_m ? INFINITY : b.hi_m,
                                       g.cafe.reach_m);
    if (!band) continue;
    const std::vector<double> lost = geo.bed_areas_in_band_m2(band->first, band->second);
    for (std::size_t i = 0; i < lost.size(); ++i) {
      if (lost[i] > 1e-9) {
        res.lost_coverage.push_back({g.beds[i].id, b.obstacles, lost[i], std::max(0.0, band->first),
                                     std::min(g.width_m, band->second)});
      }
    }
  }
  res.bed_regions = geo.regions();
  res.covered_regions = cov.covered_regions;
  for (double y : lines_y) res.reach_regions.push_back(reach_polygon(y, g.cafe.reach_m, h.lo, h.hi));

  if (h.layouts.empty()) {
    // Cannot happen: the anchors alone always make a layout.
    throw std::logic_error("no support layout");
  }

  // 2. Per line: the counts its closed-form work allows, their candidates, the cheapest
  //    feasible one; the work limits are checked for every line before any planning.
  Designer designer(h, res, stop);
  res.feasible = true;
  res.ipopt_status = "Solve_Succeeded";
  std::vector<LineState> st(lines_y.size());
  for (std::size_t li = 0; li < lines_y.size(); ++li) {
    LineState& s = st[li];
    s.work = closed_form_work(h, cov.assigned_m2[li]);
    s.range = count_range(h, s.work, li);
    if (!s.range.failed.empty()) continue;  // no day to plan: the answer is infeasible
    design_limits::check(std::round(s.work.tasks_per_day), design_limits::max_day_tasks, "day_tasks", "tasks",
                         (g.source.empty() ? "" : g.source + ": ") + "$.work (the representative day of line " +
                             std::to_string(li) + ")");
  }
  for (std::size_t li = 0; li < lines_y.size(); ++li) {
    LineState& s = st[li];
    s.done = true;
    if (!s.range.failed.empty()) {
      fail_line(res, li, s.range.failed, s.range.reason);
      continue;
    }
    const std::vector<const Candidate*> rows = designer.rows(s.range.from, s.range.to);
    s.chosen = designer.choose(rows);
    if (!s.chosen) {
      designer.explain_failure(li, rows);
      continue;
    }
    s.first_cafes = s.chosen->cafes;
    s.seed = day_seed(g.seed, li);
    s.day = representative_day(g, cov.assigned_regions[li], s.work.tasks_per_day, s.seed);
    s.done = false;
  }

  // 3. Throughput by the planner: plan every pending line's day (in parallel, the lines
  //    are independent); a line whose day misses the shift gets one CAFE more and its
  //    structure re-solved, until its day fits or no more CAFEs fit.
  PlanOptions day_options = day_plan_options(g.seed);
  day_options.terminate = [&stop] { return stop(); };  // stops the day's search, then the design
  const int most = static_cast<int>(std::min(h.n_fit, design_limits::max_cafes_per_line));
  for (;;) {
    std::vector<std::size_t> pending;
    for (std::size_t li = 0; li < st.size(); ++li) {
      if (!st[li].done) pending.push_back(li);
    }
    if (pending.empty()) break;
    parallel_for(pending.size(), 0, [&](std::size_t k) {
      LineState& s = st[pending[k]];
      const LineSetup setup{g.name + " line " + std::to_string(pending[k]), s.chosen->pretension_N,
                            s.chosen->layout.supports_m, s.chosen->cafes};
      s.planned = plan_day(g, setup, s.day, s.seed, day_options);
    });
    stop.check();  // the days planned may have been cut short: nothing of them is used
    for (std::size_t li : pending) {
      LineState& s = st[li];
      if (s.planned.makespan_s <= g.work.shift_s) {
        s.done = true;
        continue;
      }
      const int n = s.chosen->cafes;
      s.missed[n] = s.planned;
      const std::string missed = "the planner's representative day (" + std::to_string(s.planned.tasks) +
                                 " tasks) takes " +
                                 (std::isfinite(s.planned.makespan_s) ? fmt(s.planned.makespan_s) + " s"
                                                                      : "longer than the planner could find (" +
                                                                            s.planned.reason + ")") +
                                 " with " + std::to_string(n) + " CAFEs, more than the " + fmt(g.work.shift_s) +
                                 " s shift";
      if (g.cafes_per_line || n + 1 > most) {
        s.done = true;
        s.chosen = nullptr;
        fail_line(res, li, "throughput",
                  missed + (g.cafes_per_line ? ", and cafes_per_line fixes the count"
                                             : ", and no more CAFEs fit on the line (" + std::to_string(most) + ")"));
        continue;
      }
      s.range.from = n + 1;
      s.range.to = std::max(s.range.to, std::min(most, n + 1));
      const std::vector<const Candidate*> rows = designer.rows(s.range.from, s.range.to);
      s.chosen = designer.choose(rows);
      if (!s.chosen) {
        s.done = true;
        designer.explain_failure(li, rows);
      }
    }
  }

  // 4. The lines' designs, their trade-off tables (from the closed-form count on) and
  //    the totals.
  for (std::size_t li = 0; li < lines_y.size(); ++li) {
    const LineState& s = st[li];
    LineDesign line;
    line.y_m = lines_y[li];
    line.area_m2 = cov.assigned_m2[li];
    line.tasks_per_day = s.work.tasks_per_day;
    line.min_cafes = s.work.min_cafes;
    line.clamp_holding_N = h.holding_N;
    if (s.range.failed.empty()) {
      const int first = g.cafes_per_line ? *g.cafes_per_line : static_cast<int>(s.work.min_cafes);
      for (const Candidate* c : designer.rows(first, s.range.to)) {
        TradeOffRow row = trade_off_row(*c);
        if (const auto m = s.missed.find(c->cafes); m != s.missed.end() && row.feasible) {
          row.feasible = false;
          row.status = "misses the shift: the planner's day takes " +
                       (std::isfinite(m->second.makespan_s) ? fmt(m->second.makespan_s) + " s" : "too long");
        } else if (c->cafes < s.range.from && row.feasible) {
          row.feasible = false;
          row.status = "misses the shift: fewer CAFEs than a count whose day missed it";
        }
        line.trade_off.push_back(row);
      }
    }
    if (s.chosen) {
      line.day = s.planned;
      line.cafes_added = s.chosen->cafes - s.first_cafes;
      fill_line(h, *s.chosen, li, s.work.total_s, line);
      if (s.chosen->nlp.status != "Solve_Succeeded" && res.ipopt_status == "Solve_Succeeded") {
        res.ipopt_status = s.chosen->nlp.status;
      }
      res.cost += line.cost;
      for (const auto& con : line.constraints) res.constraints.push_back(con);
    }
    res.lines.push_back(std::move(line));
  }
  if (!res.feasible) res.cost = 0;
  return res;
}

}  // namespace cafes
