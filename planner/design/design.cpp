// The design pipeline: coverage → per line enumeration of CAFE counts → Ipopt relaxation
// → snapping of supports to posts → Ipopt re-solve → elastic-model checks (NLopt worst
// placement) → cheapest feasible candidate.
#include "cafes/planner/design/design.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "cafes/core/error.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/models/rig.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/planner/design/nlp/model.hpp"
#include "cafes/planner/design/nlp/solvers.hpp"

namespace cafes {

using namespace design;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double x, int precision = 6) {
  std::ostringstream os;
  os.precision(precision);
  os << x;
  return os.str();
}

/// Supports along a line and the spans they make.
struct Layout {
  std::vector<double> supports_m;
  std::vector<double> bounds_m;  ///< 0, supports..., L
  double max_span_m = 0;
};

Layout make_layout(double L, std::vector<double> supports) {
  Layout l;
  l.supports_m = std::move(supports);
  l.bounds_m.push_back(0);
  for (double s : l.supports_m) l.bounds_m.push_back(s);
  l.bounds_m.push_back(L);
  for (std::size_t i = 0; i + 1 < l.bounds_m.size(); ++i) {
    l.max_span_m = std::max(l.max_span_m, l.bounds_m[i + 1] - l.bounds_m[i]);
  }
  return l;
}

/// Fewest supports at `posts` (interior, sorted) so no span exceeds `max_span`: from the
/// left anchor, always jump to the farthest post within reach (optimal for this
/// covering problem). nullopt when some gap between posts is longer.
std::optional<std::vector<double>> greedy_supports(double L, const std::vector<double>& posts, double max_span) {
  std::vector<double> out;
  double at = 0;
  std::size_t i = 0;
  const double tol = 1e-9 * L;
  while (L - at > max_span + tol) {
    std::optional<double> next;
    while (i < posts.size() && posts[i] - at <= max_span + tol) {
      if (posts[i] > at) next = posts[i];
      ++i;
    }
    if (!next) return std::nullopt;
    out.push_back(*next);
    at = *next;
  }
  return out;
}

/// For each achievable support count, the layout with the smallest longest span
/// (ties: fewest supports). Sorted by support count, longest span decreasing.
std::vector<Layout> candidate_layouts(double L, const std::vector<double>& posts) {
  std::vector<double> pts = {0};
  for (double p : posts) pts.push_back(p);
  pts.push_back(L);
  std::vector<double> spans;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (std::size_t j = i + 1; j < pts.size(); ++j) spans.push_back(pts[j] - pts[i]);
  }
  std::sort(spans.begin(), spans.end(), std::greater<>());
  std::vector<Layout> out;
  for (double d : spans) {
    const auto s = greedy_supports(L, posts, d);
    if (!s) break;  // smaller spans are not achievable either
    if (!out.empty() && out.back().supports_m.size() == s->size()) {
      if (d < out.back().max_span_m) out.back() = make_layout(L, *s);
      continue;
    }
    out.push_back(make_layout(L, *s));
  }
  return out;
}

/// Constants of one house shared by every line.
struct House {
  const Greenhouse* g = nullptr;
  double L = 0, lo = 0, hi = 0, pitch = 0;
  double load_N = 0, w_N_per_m = 0, mass_kg = 0;
  double holding_N = 0, accel_mps2 = 0;
  std::vector<double> posts;  // interior
  std::vector<Layout> layouts;
  int n_fit = 0;
};

House make_house(const Greenhouse& g) {
  House h;
  h.g = &g;
  h.L = g.length_m;
  h.lo = g.cafe.length_m / 2;
  h.hi = g.length_m - g.cafe.length_m / 2;
  h.pitch = g.cafe.length_m + g.limits.min_gap_m;
  h.mass_kg = g.cafe.mass_kg + g.cafe.payload_kg;
  h.load_N = h.mass_kg * kGravity_mps2;
  h.w_N_per_m = g.cable.count * g.cable.mass_per_m_kg * kGravity_mps2;
  h.holding_N = g.friction * hertz_force_N(g.pad_modulus_Pa, g.cam_radius_m, g.pad_deformation_m);
  h.accel_mps2 = g.speed_mps / g.accel_time_s;
  for (double p : g.posts_x_m) {
    if (p > 1e-9 * h.L && p < h.L * (1 - 1e-9)) h.posts.push_back(p);
  }
  h.layouts = candidate_layouts(h.L, h.posts);
  h.n_fit = static_cast<int>(std::floor((h.hi - h.lo) / h.pitch + 1e-9)) + 1;
  return h;
}

Rig make_rig(const House& h, double pretension_N, const std::vector<double>& supports) {
  const Greenhouse& g = *h.g;
  Rig r;
  r.name = g.name;
  r.span_m = h.L;
  r.travel_min_m = h.lo;
  r.travel_max_m = h.hi;
  r.min_gap_m = g.limits.min_gap_m;
  r.supports_m = supports;
  r.drive.speed_mps = g.speed_mps;
  r.clamp.switch_time_s = g.switch_time_s;
  r.clamp.cam_radius_m = g.cam_radius_m;
  r.clamp.pad_modulus_Pa = g.pad_modulus_Pa;
  r.clamp.pad_deformation_m = g.pad_deformation_m;
  r.clamp.friction = g.friction;
  r.clamp.accel_time_s = g.accel_time_s;
  r.cables.count = g.cable.count;
  r.cables.pretension_N = pretension_N;
  r.cables.EA_N = g.cable.EA_N;
  r.cables.mass_per_m_kg = g.cable.mass_per_m_kg;
  r.cables.breaking_load_N = g.cable.breaking_load_N;
  r.sag_model = SagModel::elastic;
  return r;
}

/// Makes a placement feasible: sorted, inside [lo, hi], neighbours ≥ pitch apart,
/// and off the supports (a CAFE exactly on a support is moved 1 µm).
std::vector<double> normalise(const House& h, const Layout& layout, std::vector<double> x) {
  std::sort(x.begin(), x.end());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = std::max(x[i], i == 0 ? h.lo : x[i - 1] + h.pitch);
  }
  for (std::size_t i = x.size(); i-- > 0;) {
    x[i] = std::min(x[i], i + 1 == x.size() ? h.hi : x[i + 1] - h.pitch);
  }
  for (double& xi : x) {
    xi = std::clamp(xi, h.lo, h.hi);
    for (double s : layout.supports_m) {
      if (std::abs(xi - s) < 1e-7) xi = s + 1e-6;
    }
  }
  return x;
}

std::vector<PointLoad> loads_at(const House& h, const std::vector<double>& x) {
  std::vector<PointLoad> loads;
  for (double xi : x) loads.push_back({xi, h.mass_kg});
  return loads;
}

/// Largest taut-string moment along the line for CAFEs at `x`, N·m.
double layout_moment(const House& h, const Layout& layout, const std::vector<double>& x) {
  double best = 0;
  for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
    const double a = layout.bounds_m[s], b = layout.bounds_m[s + 1];
    std::vector<double> in;
    for (double xi : x) {
      if (xi > a && xi < b) in.push_back(xi - a);
    }
    best = std::max(best, span_max_moment(b - a, in, h.load_N, h.w_N_per_m));
  }
  return best;
}

/// Taut-string moment at x_m for CAFEs at `x`, N·m.
double moment_at(const House& h, const Layout& layout, const std::vector<double>& x, double x_m) {
  for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
    const double a = layout.bounds_m[s], b = layout.bounds_m[s + 1];
    if (x_m < a || x_m > b) continue;
    const double S = b - a, u = x_m - a;
    double M = h.w_N_per_m * u * (S - u) / 2;
    for (double xi : x) {
      if (xi > a && xi < b) {
        const double ai = xi - a;
        M += h.load_N * (u <= ai ? u * (S - ai) / S : ai * (S - u) / S);
      }
    }
    return M;
  }
  return 0;
}

/// Largest end reaction of any span for CAFEs at `x`, N.
double layout_shear(const House& h, const Layout& layout, const std::vector<double>& x) {
  double best = 0;
  for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
    const double a = layout.bounds_m[s], b = layout.bounds_m[s + 1], S = b - a;
    double RL = h.w_N_per_m * S / 2, RR = RL;
    for (double xi : x) {
      if (xi > a && xi < b) {
        RL += h.load_N * (b - xi) / S;
        RR += h.load_N * (xi - a) / S;
      }
    }
    best = std::max({best, RL, RR});
  }
  return best;
}

std::vector<double> even_placement(const House& h, int n) {
  std::vector<double> x;
  for (int i = 1; i <= n; ++i) x.push_back(h.L * i / (n + 1));
  return x;
}

/// The analytic worst case: the packed train in the span where it makes the largest
/// moment, at its optimal position; CAFEs that do not fit wait at the far end.
std::vector<double> analytic_placement(const House& h, const Layout& layout, int n) {
  double best = -1;
  std::vector<double> x;
  for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
    const double a = layout.bounds_m[s], b = layout.bounds_m[s + 1];
    const TrainMoment tm = worst_train_moment(b - a, n, h.load_N, h.pitch, h.w_N_per_m);
    if (tm.moment_Nm > best + 1e-12) {
      best = tm.moment_Nm;
      x.clear();
      for (int i = 0; i < tm.loads; ++i) x.push_back(a + tm.first_m + i * h.pitch);
      const bool left_half = a + (b - a) / 2 < h.L / 2;
      for (int i = 0; i < n - tm.loads; ++i) x.push_back(left_half ? h.hi - i * h.pitch : h.lo + i * h.pitch);
    }
  }
  return normalise(h, layout, x);
}

/// The train packed against the left end of the longest span (steepest cable slope).
std::vector<double> tension_placement(const House& h, const Layout& layout, int n) {
  std::size_t longest = 0;
  for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
    if (layout.bounds_m[s + 1] - layout.bounds_m[s] > layout.bounds_m[longest + 1] - layout.bounds_m[longest]) {
      longest = s;
    }
  }
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(layout.bounds_m[longest] + 1e-6 + i * h.pitch);
  return normalise(h, layout, x);
}

/// One candidate (CAFE count, support layout) solved and checked.
struct Candidate {
  int cafes = 0;
  Layout layout;
  bool feasible = false;
  std::string status;          // "feasible" | "infeasible: <c>" | Ipopt status
  std::string failed;          // constraint name when infeasible
  std::string reason;
  bool solver_failure = false;
  NlpResult nlp;
  LineProblemData data;
  double pretension_N = 0, cost = kInf;
  std::vector<double> sag_positions;   // where the sag check was made (analytic/even/NLopt)
  std::vector<double> analytic_positions;
  double elastic_sag_m = 0, analytic_elastic_sag_m = 0, taut_sag_m = 0;
  double elastic_tension_N = 0, elastic_anchor_N = 0;  // per cable; one anchor, all cables
  SagResult worst_elastic;
  std::string nlopt_result;
  int nlopt_evaluations = 0;
  int ipopt_solves = 0;
};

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

/// Closed-form feasibility of a fixed layout in the pretension T (per cable): the sag
/// and clamp limits ask for T ≥ something, tension and anchor limits allow T ≤
/// something. Returns the failing constraint and the reason, or "" when feasible.
std::pair<std::string, std::string> diagnose(const LineProblemData& d) {
  const double c = d.cables, M = d.fixed_moment_Nm, V = d.fixed_shear_N;
  const double T_sag = d.kappa_sag * M / (c * d.max_sag_m);
  auto t_for_total = [&](double Qmax) {  // largest T with κ_T·√(H² + V²) ≤ Qmax
    const double q = Qmax / d.kappa_tension;
    return q > V ? std::sqrt(q * q - V * V) / c : -kInf;
  };
  const double T_ten = t_for_total(d.max_tension_N * c);
  const double T_anc = t_for_total(d.max_anchor_N);
  double T_clamp = 0;
  const double r = (d.clamp_holding_N / d.cafe_mass_kg - d.accel_mps2) / kGravity_mps2;  // allowed sin(slope)
  if (r <= 0) {
    return {"clamp_holding", "the clamp holds " + num(d.clamp_holding_N) + " N but accelerating a CAFE of " +
                                 num(d.cafe_mass_kg) + " kg to strand speed needs " +
                                 num(d.cafe_mass_kg * d.accel_mps2) + " N even on a level cable"};
  }
  if (r < 1) T_clamp = V * std::sqrt(1 - r * r) / r / c;
  const double need = std::max(T_sag, T_clamp);
  const double allow = std::min(T_ten, T_anc);
  if (need <= allow) return {"", ""};
  const std::string cap = T_ten <= T_anc ? "max_tension" : "anchor_load";
  const std::string cap_text = T_ten <= T_anc
                                   ? "the tension limit (breaking load / safety factor = " + num(d.max_tension_N) + " N per cable)"
                                   : "the anchor load limit (" + num(d.max_anchor_N) + " N)";
  if (T_sag >= T_clamp) {
    return {"worst_sag", "the sag limit " + num(d.max_sag_m * 1000) + " mm needs a pretension of " + num(T_sag) +
                             " N per cable but " + cap_text + " allows at most " + num(std::max(allow, 0.0)) + " N"};
  }
  return {"clamp_holding", "holding the CAFEs on the cable slope needs a pretension of " + num(T_clamp) +
                               " N per cable but " + cap_text + " allows at most " + num(std::max(allow, 0.0)) + " N"};
}

/// Solves and checks one (count, layout) candidate; `search` adds the NLopt search
/// for a worse placement than the analytic one.
Candidate evaluate(const House& h, int cafes, const Layout& layout, bool search, bool confirm_infeasible = false) {
  const Greenhouse& g = *h.g;
  Candidate cand;
  cand.cafes = cafes;
  cand.layout = layout;
  LineProblemData d = base_data(h, cafes);
  d.relaxed = false;
  d.fixed_supports = static_cast<int>(layout.supports_m.size());
  const bool even = g.placement == Placement::even;
  std::vector<double> placement;
  if (even) {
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
  cand.analytic_positions = placement;
  const std::vector<double> ten_placement = even ? placement : tension_placement(h, layout, cafes);
  std::vector<double> worst = placement;  // the worst placement known so far

  // The elastic check of pretension T: sag at the analytic (or even) placement, at the
  // best worse placement NLopt finds (when `search_now`) and at the best known one;
  // tension also with the train against an end. Returns (κ_sag, κ_tension).
  auto check = [&](double T, bool search_now) {
    const double H = g.cable.count * T;
    const Rig rig = make_rig(h, T, layout.supports_m);
    const SagResult e_an = solve_sag_elastic(rig, loads_at(h, placement));
    const SagResult e_ten = solve_sag_elastic(rig, loads_at(h, ten_placement));
    SagResult e_worst = e_an;
    std::vector<double> worst_x = placement;
    if (worst != placement) {
      const SagResult e_k = solve_sag_elastic(rig, loads_at(h, worst));
      if (e_k.max_sag_m > e_worst.max_sag_m) e_worst = e_k, worst_x = worst;
    }
    if (search_now) {
      // NLopt from the analytic worst case, the best known, the even placement and the
      // packed train centred in each of the two longest spans.
      std::vector<std::vector<double>> starts = {placement, normalise(h, layout, even_placement(h, cafes))};
      if (worst != placement) starts.push_back(worst);
      std::vector<std::size_t> order(layout.bounds_m.size() - 1);
      for (std::size_t s = 0; s < order.size(); ++s) order[s] = s;
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return layout.bounds_m[a + 1] - layout.bounds_m[a] > layout.bounds_m[b + 1] - layout.bounds_m[b];
      });
      for (std::size_t k = 0; k < std::min<std::size_t>(2, order.size()); ++k) {
        const double mid = (layout.bounds_m[order[k]] + layout.bounds_m[order[k] + 1]) / 2;
        std::vector<double> x;
        for (int i = 0; i < cafes; ++i) x.push_back(mid + (i - (cafes - 1) / 2.0) * h.pitch);
        starts.push_back(normalise(h, layout, x));
      }
      auto sag_of = [&](const std::vector<double>& x) {
        return solve_sag_elastic(rig, loads_at(h, normalise(h, layout, x))).max_sag_m;
      };
      const PlacementSearch ps = search_worst_placement(sag_of, h.lo, h.hi, h.pitch, starts, 300);
      cand.nlopt_result = ps.result;
      cand.nlopt_evaluations += ps.evaluations;
      const std::vector<double> xs = normalise(h, layout, ps.positions_m);
      const SagResult e_s = solve_sag_elastic(rig, loads_at(h, xs));
      if (e_s.max_sag_m > e_worst.max_sag_m) e_worst = e_s, worst_x = xs;
    }
    const double taut = d.fixed_moment_Nm / H;  // the taut-string worst (or even) sag
    const double Q = std::hypot(H, d.fixed_shear_N);
    const double t_max = std::max({e_an.max_tension_N, e_ten.max_tension_N, e_worst.max_tension_N});
    cand.pretension_N = T;
    cand.sag_positions = worst_x;
    cand.worst_elastic = e_worst;
    cand.elastic_sag_m = e_worst.max_sag_m;
    cand.analytic_elastic_sag_m = e_an.max_sag_m;
    cand.taut_sag_m = taut;
    cand.elastic_tension_N = t_max / g.cable.count;
    cand.elastic_anchor_N = std::max({e_an.anchor_force_N, e_ten.anchor_force_N, e_worst.anchor_force_N});
    worst = worst_x;
    return std::pair<double, double>(taut > 0 ? e_worst.max_sag_m / taut : 1.0, t_max / Q);
  };
  auto within = [&] {
    return cand.elastic_sag_m <= d.max_sag_m && cand.elastic_tension_N <= d.max_tension_N &&
           cand.elastic_anchor_N <= d.max_anchor_N;
  };

  // Warm start of the calibration: the elastic ratios at the taut-string pretension
  // that meets the sag limit (κ depends only weakly on the pretension).
  if (const double T0 = d.fixed_moment_Nm / (g.cable.count * d.max_sag_m); T0 > 0) {
    std::tie(d.kappa_sag, d.kappa_tension) = check(T0, false);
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
    const auto [k_sag, k_ten] = check(cand.nlp.x[0] * 1000.0, search_now);
    searched = searched || search_now;
    cand.cost = cand.nlp.f;
    const bool settled = std::abs(k_sag - d.kappa_sag) <= 1e-7 * d.kappa_sag &&
                         std::abs(k_ten - d.kappa_tension) <= 1e-7 * d.kappa_tension;
    d.kappa_sag = k_sag;
    d.kappa_tension = k_ten;
    if ((settled || iter >= 8) && (searched || !search || even)) {
      // Ipopt meets its constraints to its tolerances (it relaxes bounds by 1e-8
      // relative): polish the pretension until the elastic check holds exactly.
      for (int p = 0; p < 8 && !within(); ++p) {
        double T = cand.pretension_N;
        if (cand.elastic_sag_m > d.max_sag_m) {
          T *= cand.elastic_sag_m / d.max_sag_m * (1 + 1e-9);
        } else {
          T *= std::min(d.max_tension_N / cand.elastic_tension_N, d.max_anchor_N / cand.elastic_anchor_N) * (1 - 1e-9);
        }
        check(T, false);
      }
      if (!within()) break;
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

/// Indices of the layouts to snap to around the relaxed span `span_m` (layouts are
/// ordered by longest span decreasing).
std::vector<std::size_t> snap_neighbourhood(const std::vector<Layout>& layouts, double span_m) {
  std::size_t i = 0;
  while (i + 1 < layouts.size() && layouts[i + 1].max_span_m >= span_m - 1e-9) ++i;
  // layouts[i] is the last with max span >= span_m: the neighbours on both sides.
  std::vector<std::size_t> out;
  for (std::size_t k = (i >= 1 ? i - 1 : 0); k <= std::min(layouts.size() - 1, i + 2); ++k) out.push_back(k);
  return out;
}

struct CountResult {
  std::vector<Candidate> candidates;
  std::string relaxed_status;
  double relaxed_span_m = 0, relaxed_cost = 0;
  int ipopt_solves = 0;
};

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

}  // namespace

DesignResult design_greenhouse(const Greenhouse& g) {
  DesignResult res;
  res.name = g.name;
  res.placement = g.placement;
  const House h = make_house(g);

  // 1. Geometry.
  BedGeometry geo(g);
  std::vector<double> lines_y = g.lines_y_m.empty() ? place_lines(geo.y_extents(), g.cafe.reach_m) : g.lines_y_m;
  const CoverageResult cov = geo.coverage(lines_y, g.cafe.reach_m, h.lo, h.hi);
  res.bed_area_m2 = cov.bed_area_m2;
  res.covered_area_m2 = cov.covered_area_m2;
  res.coverage = cov.fraction;
  res.bed_regions = geo.regions();
  res.covered_regions = cov.covered_regions;
  for (double y : lines_y) res.reach_regions.push_back(reach_polygon(y, g.cafe.reach_m, h.lo, h.hi));

  if (h.layouts.empty()) {
    // Cannot happen: the anchors alone always make a layout.
    throw std::logic_error("no support layout");
  }

  // 2. Per line; the structure depends only on the CAFE count, so counts are cached.
  std::map<int, CountResult> by_count;
  std::map<int, Candidate> final_by_count;
  res.feasible = true;
  res.ipopt_status = "Solve_Succeeded";
  for (std::size_t li = 0; li < lines_y.size(); ++li) {
    LineDesign line;
    line.y_m = lines_y[li];
    line.area_m2 = cov.assigned_m2[li];
    line.tasks_per_day = g.work.tasks_per_m2_per_day * line.area_m2;
    const double task_s = g.work.task_duration_s + 2 * g.switch_time_s;  // stop: two clamp switches
    const double travel_s = 2 * (h.hi - h.lo) / g.speed_mps;           // each zone swept out and back
    const double total_s = line.tasks_per_day * task_s + travel_s;
    line.min_cafes = std::max(1, static_cast<int>(std::ceil(total_s / g.work.shift_s - 1e-9)));
    line.clamp_holding_N = h.holding_N;

    int n_from = line.min_cafes, n_to = std::min(h.n_fit, line.min_cafes + g.max_extra_cafes);
    std::string pre_fail, pre_reason;
    if (g.cafes_per_line) {
      n_from = n_to = *g.cafes_per_line;
      if (*g.cafes_per_line < line.min_cafes) {
        pre_fail = "throughput";
        pre_reason = "the line's " + num(line.tasks_per_day) + " daily tasks need " + std::to_string(line.min_cafes) +
                     " CAFEs within the " + num(g.work.shift_s) + " s shift, but cafes_per_line is " +
                     std::to_string(*g.cafes_per_line);
      }
    }
    if (pre_fail.empty() && n_from > h.n_fit) {
      pre_fail = "throughput";
      pre_reason = "the line's " + num(line.tasks_per_day) + " daily tasks need " + std::to_string(n_from) +
                   " CAFEs within the shift, but only " + std::to_string(h.n_fit) + " fit on the " + num(h.L) +
                   " m line";
    }
    if (!pre_fail.empty()) {
      res.feasible = false;
      if (res.failed_constraint.empty()) {
        res.failed_constraint = pre_fail;
        res.reason = pre_reason;
        res.failed_line = static_cast<int>(li);
      }
      res.lines.push_back(std::move(line));
      continue;
    }

    std::vector<const Candidate*> rows;
    for (int n = n_from; n <= n_to; ++n) {
      auto it = by_count.find(n);
      if (it == by_count.end()) {
        it = by_count.emplace(n, design_count(h, n)).first;
        res.ipopt_solves += it->second.ipopt_solves;
        for (const Candidate& c : it->second.candidates) res.ipopt_failures += c.solver_failure ? 1 : 0;
      }
      for (const Candidate& c : it->second.candidates) rows.push_back(&c);
    }
    for (const Candidate* c : rows) {
      TradeOffRow row;
      row.cafes = c->cafes;
      row.supports = static_cast<int>(c->layout.supports_m.size());
      row.max_span_m = c->layout.max_span_m;
      row.pretension_N = c->pretension_N;
      row.worst_sag_m = c->elastic_sag_m;
      row.cost = c->feasible ? c->cost : 0;
      row.feasible = c->feasible;
      row.status = c->status;
      line.trade_off.push_back(row);
    }
    // 3. Cheapest feasible candidate, confirmed by the NLopt placement search.
    std::vector<const Candidate*> order;
    for (const Candidate* c : rows) {
      if (c->feasible) order.push_back(c);
    }
    std::stable_sort(order.begin(), order.end(), [](const Candidate* a, const Candidate* b) { return a->cost < b->cost; });
    const Candidate* chosen = nullptr;
    Candidate confirmed;
    for (const Candidate* c : order) {
      const auto key = c->cafes * 100000 + static_cast<int>(c->layout.supports_m.size());
      auto it = final_by_count.find(key);
      if (it == final_by_count.end()) {
        it = final_by_count.emplace(key, evaluate(h, c->cafes, c->layout, g.placement == Placement::worst)).first;
        res.ipopt_solves += it->second.ipopt_solves;
      }
      res.nlopt_evaluations += it->second.nlopt_evaluations;
      if (it->second.feasible) {
        confirmed = it->second;
        chosen = &confirmed;
        break;
      }
    }
    if (!chosen) {
      res.feasible = false;
      // Report the most favourable candidate's failure (most supports, fewest CAFEs).
      const Candidate* why = nullptr;
      for (const Candidate* c : rows) {
        if (!why || c->cafes < why->cafes ||
            (c->cafes == why->cafes && c->layout.supports_m.size() > why->layout.supports_m.size())) {
          why = c;
        }
      }
      // A candidate Ipopt failed on might have been feasible: that is not an answer.
      for (const Candidate* c : rows) {
        if (c->solver_failure) {
          throw SolverFailure("line " + std::to_string(li) + ", " + std::to_string(c->cafes) + " CAFEs, " +
                              std::to_string(c->layout.supports_m.size()) + " supports: Ipopt returned " + c->status);
        }
      }
      if (res.failed_constraint.empty()) {
        res.failed_constraint = why ? why->failed : "worst_sag";
        res.reason = why ? why->reason : "no candidate";
        if (why) {
          res.reason += " (" + std::to_string(why->cafes) + " CAFEs, " + std::to_string(why->layout.supports_m.size()) +
                        " supports, longest span " + num(why->layout.max_span_m) + " m)";
        }
        res.failed_line = static_cast<int>(li);
      }
      if (why) {
        const Candidate confirmed_failure = evaluate(h, why->cafes, why->layout, false, true);
        res.ipopt_solves += confirmed_failure.ipopt_solves;
        res.ipopt_status = confirmed_failure.nlp.status;
        res.reason += "; Ipopt: " + confirmed_failure.nlp.status;
      }
      res.lines.push_back(std::move(line));
      continue;
    }

    const Candidate& c = *chosen;
    line.supports_m = c.layout.supports_m;
    line.pretension_N = c.pretension_N;
    line.cafes = c.cafes;
    line.worst_sag_m = c.elastic_sag_m;
    line.max_tension_N = c.elastic_tension_N;
    line.anchor_load_N = c.elastic_anchor_N;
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

    const std::string prefix = "line[" + std::to_string(li) + "].";
    const double scale = std::max(1.0, std::abs(c.cost));
    auto lam = [&](int k) { return std::max(0.0, c.nlp.lambda[k]); };
    line.constraints.push_back(make_constraint(prefix + "worst_sag", "m", line.worst_sag_m, g.limits.max_sag_m, lam(kSag), scale));
    line.constraints.push_back(make_constraint(prefix + "max_tension", "N", line.max_tension_N,
                                               c.data.max_tension_N, lam(kTension), scale));
    line.constraints.push_back(make_constraint(prefix + "anchor_load", "N", line.anchor_load_N,
                                               g.limits.max_anchor_load_N, lam(kAnchor), scale));
    line.constraints.push_back(make_constraint(prefix + "clamp_holding", "N", line.clamp_required_N, h.holding_N,
                                               lam(kClamp), scale));
    {
      DesignConstraint t = make_constraint(prefix + "throughput", "s", line.work_time_per_cafe_s, g.work.shift_s,
                                           std::nullopt, scale);
      // Integer: binding when one CAFE fewer would not finish the day's work.
      t.binding = c.cafes > 1 && total_s / (c.cafes - 1) > g.work.shift_s;
      line.constraints.push_back(t);
    }
    if (c.nlp.status != "Solve_Succeeded" && res.ipopt_status == "Solve_Succeeded") res.ipopt_status = c.nlp.status;

    // Worst-case profile: taut string × κ, dense, and the elastic nodes.
    const double H = g.cable.count * c.pretension_N;
    for (int k = 0; k <= 600; ++k) {
      const double x = h.L * k / 600.0;
      line.profile_m.emplace_back(x, c.data.kappa_sag * moment_at(h, c.layout, c.sag_positions, x) / H);
    }
    for (std::size_t k = 0; k < c.worst_elastic.node_position_m.size(); ++k) {
      line.elastic_nodes_m.emplace_back(c.worst_elastic.node_position_m[k], c.worst_elastic.node_sag_m[k]);
    }
    line.elastic_profile_m = sag_profile(make_rig(h, c.pretension_N, c.layout.supports_m), c.worst_elastic);
    res.cost += line.cost;
    for (const auto& con : line.constraints) res.constraints.push_back(con);
    res.lines.push_back(std::move(line));
  }
  if (!res.feasible) res.cost = 0;
  return res;
}

}  // namespace cafes
