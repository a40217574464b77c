#include "cafes/models/scale.hpp"

#include <boost/math/tools/roots.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "cafes/core/error.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/core/version.hpp"

namespace cafes {

namespace {

Rig span_rig(const Rig& rig, double span_m) {
  Rig r = rig;
  // The cable stays the same cable: keep its EA (and the paper's k) from the rig's own
  // span when they were derived from the other one.
  if (!r.cables.EA_N) r.cables.EA_N = rig.axial_stiffness_N();
  if (!r.cables.stiffness_N_per_m) r.cables.stiffness_N_per_m = rig.paper_stiffness_N_per_m();
  r.span_m = span_m;
  r.travel_min_m = 0;
  r.travel_max_m = span_m;
  r.supports_m.clear();
  return r;
}

SagResult solve_even(const Rig& rig, int n, double mass_kg, double pretension_N) {
  Rig r = rig;
  r.cables.pretension_N = pretension_N;
  std::vector<PointLoad> loads;
  loads.reserve(static_cast<std::size_t>(n));
  for (int i = 1; i <= n; ++i) loads.push_back({rig.span_m * i / (n + 1), mass_kg});
  SagResult s = solve_sag(r, loads);
  if (!s.converged) {
    throw Infeasible("the " + std::string(to_string(rig.sag_model)) + " sag solver did not converge (span " +
                     std::to_string(rig.span_m) + " m, " + std::to_string(n) + " CAFEs, pretension " +
                     std::to_string(pretension_N) + " N per cable; largest force imbalance " +
                     std::to_string(s.max_residual_N) + " N after " + std::to_string(s.iterations) + " iterations)");
  }
  return s;
}

}  // namespace

double even_cafes_max_sag(const Rig& rig, int n, double mass_kg, double pretension_N) {
  return solve_even(rig, n, mass_kg, pretension_N).max_sag_m;
}

double scale_study_work(const ScaleStudyOptions& o) {
  double per_span = 0;
  for (int n : o.cafe_counts) per_span += (static_cast<double>(o.pretensions_N.size()) + 40) * (n + 16.0);
  return per_span * static_cast<double>(o.spans_m.size());
}

ScaleStudy run_scale_study(const Rig& rig, const ScaleStudyOptions& o) {
  CAFES_REQUIRE(!o.spans_m.empty() && !o.cafe_counts.empty() && !o.pretensions_N.empty(), "empty study");
  for (double s : o.spans_m) CAFES_REQUIRE(s > 0 && std::isfinite(s), "span " << s);
  for (int n : o.cafe_counts) CAFES_REQUIRE(n >= 1, "CAFE count " << n);
  for (double p : o.pretensions_N) CAFES_REQUIRE(p > 0 && std::isfinite(p), "pretension " << p);
  CAFES_REQUIRE(o.max_sag_m > 0 && o.cafe_mass_kg > 0 && o.search_max_pretension_N > 1,
                "max_sag_m = " << o.max_sag_m << ", cafe_mass_kg = " << o.cafe_mass_kg);
  ScaleStudy study;
  study.options = o;
  const double n_cables = rig.cables.count;
  for (double span : o.spans_m) {
    const Rig r = span_rig(rig, span);
    for (int n : o.cafe_counts) {
      ScaleCurve c;
      c.span_m = span;
      c.cafes = n;
      for (double p : o.pretensions_N) {
        const SagResult s = solve_even(r, n, o.cafe_mass_kg, p);
        ++study.sag_solves;
        c.max_sag_m.push_back(s.max_sag_m);
        c.max_tension_per_cable_N.push_back(s.max_tension_total_N / n_cables);
      }
      // The largest sag falls monotonically with the pretension: bracket the root of
      // sag(T) − limit on a log scale of T, then TOMS 748 to 1e-9 relative.
      auto f = [&](double log_t) {
        ++study.sag_solves;
        return solve_even(r, n, o.cafe_mass_kg, std::exp(log_t)).max_sag_m - o.max_sag_m;
      };
      const double lo = std::log(1.0), hi = std::log(o.search_max_pretension_N);
      const double f_lo = f(lo), f_hi = f(hi);
      if (f_hi > 0) {
        c.required_pretension_N.reset();
      } else if (f_lo <= 0) {
        c.required_pretension_N = 1.0;
      } else {
        std::uintmax_t iters = 200;
        const auto [a, b] = boost::math::tools::toms748_solve(f, lo, hi, f_lo, f_hi,
                                                              boost::math::tools::eps_tolerance<double>(40), iters);
        c.required_pretension_N = std::exp(0.5 * (a + b));
      }
      if (c.required_pretension_N) {
        const SagResult s = solve_even(r, n, o.cafe_mass_kg, *c.required_pretension_N);
        ++study.sag_solves;
        c.required_max_tension_per_cable_N = s.max_tension_total_N / n_cables;
        c.exceeds_breaking_load = rig.cables.breaking_load_N && *c.required_max_tension_per_cable_N > *rig.cables.breaking_load_N;
      } else {
        c.exceeds_breaking_load = rig.cables.breaking_load_N.has_value();
      }
      study.curves.push_back(std::move(c));
    }
  }
  return study;
}

nlohmann::ordered_json scale_to_json(const Rig& rig, const ScaleStudy& st) {
  const ScaleStudyOptions& o = st.options;
  nlohmann::ordered_json j;
  j["format"] = "cafes.scale/2";
  j["generator"] = generator();
  j["rig"] = rig.name;
  j["sag_model"] = to_string(rig.sag_model);
  j["cables"] = rig.cables.count;
  j["cafe_mass_kg"] = o.cafe_mass_kg;
  j["max_sag_m"] = o.max_sag_m;
  j["spans_m"] = o.spans_m;
  j["cafe_counts"] = o.cafe_counts;
  j["pretensions_per_cable_N"] = o.pretensions_N;
  nlohmann::ordered_json curves = nlohmann::ordered_json::array();
  for (const ScaleCurve& c : st.curves) {
    nlohmann::ordered_json cj;
    cj["span_m"] = c.span_m;
    cj["cafes"] = c.cafes;
    cj["positions_m"] = nlohmann::ordered_json::array();
    for (int i = 1; i <= c.cafes; ++i) cj["positions_m"].push_back(c.span_m * i / (c.cafes + 1));
    cj["max_sag_m"] = c.max_sag_m;
    cj["max_tension_per_cable_N"] = c.max_tension_per_cable_N;
    cj["required_pretension_per_cable_N"] =
        c.required_pretension_N ? nlohmann::ordered_json(*c.required_pretension_N) : nullptr;
    cj["required_max_tension_per_cable_N"] =
        c.required_max_tension_per_cable_N ? nlohmann::ordered_json(*c.required_max_tension_per_cable_N) : nullptr;
    cj["exceeds_breaking_load"] = c.exceeds_breaking_load;
    curves.push_back(std::move(cj));
  }
  j["curves"] = std::move(curves);
  j["sag_solves"] = st.sag_solves;
  return j;
}

}  // namespace cafes
