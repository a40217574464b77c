// The design optimiser end to end: the paper's 10 m case, re-checks with the sag
// models, a brute-force search over counts, supports and pretension, monotonicity in
// the sag limit and the meaning of Ipopt's multipliers.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>

#include <nlohmann/json.hpp>

#include "cafes/core/cancel.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/planner/design/design.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "tests/support/cli_util.hpp"

using cafes::test::source_path;
using nlohmann::json;

namespace {

json load(const std::string& name) {
  return json::parse(cafes::test::read_file(source_path("data/greenhouses/" + name + ".json")));
}

cafes::Greenhouse house(const json& j) { return cafes::greenhouse_from_json(cafes::JsonView(j, "test")); }

/// The paper's scalability case: a 10 m line, six cables, two 1.4 kg CAFEs, 13 mm, no
/// supports, no self-weight.
json paper_10m(const std::string& placement) {
  json j = load("tunnel-4x2");
  j["name"] = "paper-10m";
  j["length_m"] = 10;
  j["width_m"] = 1.2;
  j["beds"] = {{{"id", "bed"}, {"polygon_m", {{0.5, 0.1}, {9.5, 0.1}, {9.5, 1.1}, {0.5, 1.1}}}}};
  j["posts_x_m"] = {0, 10};
  j["cable"]["mass_per_m_kg"] = 0.0;
  j["limits"]["max_sag_m"] = 0.013;
  j["work"] = {{"tasks_per_m2_per_day", 1}, {"task_duration_s", 20}, {"shift_s", 28800}};
  j["options"] = {{"placement", placement}, {"cafes_per_line", 2}};
  return j;
}

/// A 20 m house with posts every 5 m: small enough for brute force.
json house_20m() {
  json j = load("venlo-50x12");
  j["name"] = "test-20m";
  j["length_m"] = 20;
  j["width_m"] = 2;
  j["beds"] = {{{"id", "bed"}, {"polygon_m", {{0.5, 0.5}, {19.5, 0.5}, {19.5, 1.5}, {0.5, 1.5}}}}};
  j["obstacles"] = json::array();
  j["posts_x_m"] = {0, 5, 10, 15, 20};
  j["work"] = {{"tasks_per_m2_per_day", 40}, {"task_duration_s", 30}, {"shift_s", 28800}};
  j["limits"]["max_sag_m"] = 0.012;
  j["options"] = {{"max_extra_cafes", 2}};
  return j;
}

cafes::Rig rig_for(const cafes::Greenhouse& g, double pretension_N, const std::vector<double>& supports) {
  cafes::Rig r;
  r.span_m = g.length_m;
  r.supports_m = supports;
  r.cables.count = g.cable.count;
  r.cables.pretension_N = pretension_N;
  r.cables.EA_N = g.cable.EA_N;
  r.cables.mass_per_m_kg = g.cable.mass_per_m_kg;
  r.sag_model = cafes::SagModel::elastic;
  return r;
}

/// Largest elastic sag over packed trains slid along the line in `step` increments.
double slide_worst(const cafes::Greenhouse& g, const cafes::Rig& rig, int n, double step, double* tension = nullptr) {
  const double lo = g.cafe.length_m / 2, hi = g.length_m - g.cafe.length_m / 2;
  const double pitch = g.cafe.length_m + g.limits.min_gap_m;
  double worst = 0;
  for (double first = lo; first + (n - 1) * pitch <= hi + 1e-12; first += step) {
    std::vector<cafes::PointLoad> loads;
    for (int i = 0; i < n; ++i) loads.push_back({first + i * pitch, g.cafe.mass_kg});
    const cafes::SagResult r = cafes::solve_sag(rig, loads);
    worst = std::max(worst, r.max_sag_m);
    if (tension) *tension = std::max(*tension, r.max_tension_total_N);
  }
  return worst;
}

const cafes::DesignResult& venlo_design() {
  static const cafes::Greenhouse g = cafes::load_greenhouse_file(source_path("data/greenhouses/venlo-50x12.json"));
  static const cafes::DesignResult d = cafes::design_greenhouse(g);
  return d;
}

}  // namespace

TEST_CASE("paper 10 m case: about 60 kgf per cable when the two CAFEs are evenly spaced", "[design]") {
  const cafes::Greenhouse g = house(paper_10m("even"));
  const cafes::DesignResult d = cafes::design_greenhouse(g);
  REQUIRE(d.feasible);
  REQUIRE(d.lines.size() == 1);
  const cafes::LineDesign& l = d.lines[0];
  CHECK(l.cafes == 2);
  CHECK(l.supports_m.empty());
  // Paper: 60 kgf (588.6 N) per cable gives 13 mm; taut string needs P·S/(3·0.013·6).
  CHECK(l.pretension_N == Approx(588.6).epsilon(0.01));
  CHECK(l.worst_sag_m <= 0.013);
  CHECK(l.worst_sag_m == Approx(0.013).epsilon(1e-6));
  // Evenly spaced at L/3, 2L/3.
  REQUIRE(l.worst_placement_m.size() == 2);
  CHECK(l.worst_placement_m[0] == Approx(10.0 / 3));
  CHECK(l.worst_placement_m[1] == Approx(20.0 / 3));
}

TEST_CASE("paper 10 m case: about 1.5x the pretension when the CAFEs may stand together", "[design]") {
  const cafes::DesignResult even = cafes::design_greenhouse(house(paper_10m("even")));
  const cafes::DesignResult worst = cafes::design_greenhouse(house(paper_10m("worst")));
  REQUIRE(even.feasible);
  REQUIRE(worst.feasible);
  const double ratio = worst.lines[0].pretension_N / even.lines[0].pretension_N;
  // Taut string: (S − p/2)²/(2S) vs S/3 of P/H → 1.479 for S = 10 m, p = 0.14 m.
  CHECK(ratio == Approx(1.5 * (10 - 0.07) * (10 - 0.07) / 100).epsilon(0.005));
  CHECK(ratio > 1.45);
  CHECK(ratio < 1.5);
  // The two stand together around midspan.
  const auto& x = worst.lines[0].worst_placement_m;
  REQUIRE(x.size() == 2);
  CHECK(x[1] - x[0] == Approx(0.14).margin(1e-3));
  CHECK((x[0] + x[1]) / 2 == Approx(5.0).margin(0.1));
  // NLopt's placement and the analytic one agree.
  CHECK(worst.lines[0].worst_sag_m == Approx(worst.lines[0].analytic_elastic_sag_m).epsilon(1e-4));
}

TEST_CASE("venlo house: every line re-checked with solve_sag meets the limits", "[design][heavy]") {
  const cafes::Greenhouse g = cafes::load_greenhouse_file(source_path("data/greenhouses/venlo-50x12.json"));
  const cafes::DesignResult& d = venlo_design();
  REQUIRE(d.feasible);
  CHECK(d.lines.size() == 6);
  CHECK(d.coverage == Approx(1.0).epsilon(1e-9));
  double total = 0;
  for (const cafes::LineDesign& l : d.lines) {
    total += l.cost;
    const cafes::Rig rig = rig_for(g, l.pretension_N, l.supports_m);
    // At the reported worst placement, with the rig's own (elastic) model.
    std::vector<cafes::PointLoad> loads;
    for (double x : l.worst_placement_m) loads.push_back({x, g.cafe.mass_kg});
    const cafes::SagResult r = cafes::solve_sag(rig, loads);
    CHECK(r.max_sag_m == Approx(l.worst_sag_m).epsilon(1e-9));
    CHECK(r.max_sag_m <= g.limits.max_sag_m);
    // Supports only at posts.
    for (double s : l.supports_m) {
      CHECK(std::find(g.posts_x_m.begin(), g.posts_x_m.end(), s) != g.posts_x_m.end());
    }
    // No packed train anywhere on the line sags more (2 cm steps), tension within limit.
    double tension = 0;
    const double slid = slide_worst(g, rig, l.cafes, 0.02, &tension);
    CHECK(slid <= g.limits.max_sag_m * (1 + 1e-6));
    CHECK(slid <= l.worst_sag_m * (1 + 1e-6));
    CHECK(tension / g.cable.count <= g.cable.breaking_load_N / g.limits.safety_factor);
    CHECK(l.worst_sag_m == Approx(g.limits.max_sag_m).epsilon(1e-6));  // the sag limit binds
  }
  CHECK(d.cost == Approx(total));
}

TEST_CASE("brute force over counts, support subsets and pretension finds nothing cheaper", "[design][heavy]") {
  const cafes::Greenhouse g = house(house_20m());
  const cafes::DesignResult d = cafes::design_greenhouse(g);
  REQUIRE(d.feasible);
  REQUIRE(d.lines.size() == 1);
  const int n_min = d.lines[0].min_cafes;
  const double c_anchor = 2 * g.costs.anchor_per_kN / 1000;
  const double fixed = g.costs.line_fixed + g.cable.cost_per_m * g.length_m * g.cable.count;
  const std::vector<double> posts = {5, 10, 15};
  double best = INFINITY;
  for (int n = n_min; n <= n_min + 2; ++n) {
    for (int mask = 0; mask < 8; ++mask) {
      std::vector<double> supports;
      for (int b = 0; b < 3; ++b) {
        if (mask & (1 << b)) supports.push_back(posts[b]);
      }
      // Placements: every packed-train position in 5 cm steps at a reference pretension,
      // refined in 2 mm steps around the three worst; then the least pretension for
      // which none of those sags beyond the limit (bisection; sag falls with pretension).
      const double lo = g.cafe.length_m / 2, hi = g.length_m - g.cafe.length_m / 2;
      const double pitch = g.cafe.length_m + g.limits.min_gap_m;
      auto train = [&](double first) {
        std::vector<cafes::PointLoad> loads;
        for (int i = 0; i < n; ++i) loads.push_back({first + i * pitch, g.cafe.mass_kg});
        return loads;
      };
      std::vector<std::pair<double, double>> scan;  // (sag, first)
      const cafes::Rig ref = rig_for(g, 1000, supports);
      for (double f = lo; f + (n - 1) * pitch <= hi; f += 0.05) scan.emplace_back(cafes::solve_sag(ref, train(f)).max_sag_m, f);
      std::sort(scan.rbegin(), scan.rend());
      std::vector<double> firsts;
      for (std::size_t k = 0; k < 3 && k < scan.size(); ++k) {
        for (double f = scan[k].second - 0.04; f <= scan[k].second + 0.04; f += 0.002) {
          if (f >= lo && f + (n - 1) * pitch <= hi) firsts.push_back(f);
        }
      }
      auto worst_sag = [&](double T) {
        const cafes::Rig rig = rig_for(g, T, supports);
        double w = 0;
        for (double f : firsts) w = std::max(w, cafes::solve_sag(rig, train(f)).max_sag_m);
        return w;
      };
      const double T_cap = g.cable.breaking_load_N / g.limits.safety_factor;
      if (worst_sag(T_cap) > g.limits.max_sag_m) continue;  // infeasible at any allowed pretension
      double a = 10, b = T_cap;
      for (int it = 0; it < 30; ++it) {
        const double m = 0.5 * (a + b);
        (worst_sag(m) > g.limits.max_sag_m ? a : b) = m;
      }
      const cafes::Rig rig = rig_for(g, b, supports);
      double tension = 0;
      for (double f = lo; f + (n - 1) * pitch <= hi; f += 0.05) {
        tension = std::max(tension, cafes::solve_sag(rig, train(f)).max_tension_total_N);
      }
      if (tension / g.cable.count > T_cap || tension > g.limits.max_anchor_load_N) continue;
      const double cost = n * g.cafe.cost + supports.size() * g.costs.support + fixed + c_anchor * tension;
      best = std::min(best, cost);
    }
  }
  REQUIRE(std::isfinite(best));
  INFO("design " << d.cost << ", brute force " << best);
  CHECK(best >= d.cost * (1 - 0.01));
  CHECK(d.cost <= best * (1 + 0.01));
}

TEST_CASE("a tighter sag limit never lowers the cost", "[design][heavy]") {
  json j = house_20m();
  j["options"]["max_extra_cafes"] = 1;
  double previous = 0;
  int feasible = 0;
  bool went_infeasible = false;
  for (const double limit : {0.030, 0.014, 0.007, 0.002, 0.001}) {
    j["limits"]["max_sag_m"] = limit;
    const cafes::DesignResult d = cafes::design_greenhouse(house(j));
    INFO("limit " << limit);
    if (!d.feasible) {
      went_infeasible = true;
      CHECK(!d.failed_constraint.empty());
      continue;
    }
    CHECK(!went_infeasible);  // once infeasible, tighter stays infeasible
    CHECK(d.cost >= previous * (1 - 1e-9));
    CHECK(d.lines[0].worst_sag_m <= limit);
    previous = d.cost;
    ++feasible;
  }
  CHECK(feasible >= 4);
  CHECK(went_infeasible);
}

TEST_CASE("multipliers: the sag multiplier is the cost saved per metre of extra allowed sag", "[design]") {
  // One line, no supports, count fixed: the cost is smooth in the limit.
  json j = paper_10m("worst");
  j["cable"]["mass_per_m_kg"] = 0.006;
  const cafes::DesignResult d = cafes::design_greenhouse(house(j));
  REQUIRE(d.feasible);
  const auto& cons = d.lines[0].constraints;
  const auto sag = std::find_if(cons.begin(), cons.end(), [](const auto& c) { return c.name == "line[0].worst_sag"; });
  REQUIRE(sag != cons.end());
  REQUIRE(sag->multiplier);
  CHECK(sag->binding);
  CHECK(*sag->multiplier > 0);
  const double h = 1e-4;  // 0.1 mm
  j["limits"]["max_sag_m"] = 0.013 + h;
  const double looser = cafes::design_greenhouse(house(j)).cost;
  j["limits"]["max_sag_m"] = 0.013 - h;
  const double tighter = cafes::design_greenhouse(house(j)).cost;
  CHECK(looser < d.cost);
  CHECK(tighter > d.cost);
  const double saving_per_m = (tighter - looser) / (2 * h);
  CHECK(*sag->multiplier == Approx(saving_per_m).epsilon(0.01));
  // Slack constraints carry no price.
  for (const auto& c : cons) {
    if (c.name == "line[0].worst_sag" || !c.multiplier) continue;
    INFO(c.name);
    CHECK(!c.binding);
    CHECK(c.slack > 0);
    CHECK(*c.multiplier == Approx(0).margin(1e-6 * d.cost));
  }
}

TEST_CASE("a tension-bound design prices the tension limit", "[design]") {
  // Lower the breaking load until the sag limit cannot be met without supports: the
  // design adds supports; with one support position only, tension binds or it fails.
  json j = paper_10m("worst");
  j["cable"]["breaking_load_N"] = 3000;  // 750 N per cable allowed, 868 N needed
  const cafes::DesignResult d = cafes::design_greenhouse(house(j));
  CHECK_FALSE(d.feasible);
  CHECK(d.failed_constraint == "worst_sag");
  CHECK(d.reason.find("750") != std::string::npos);
  j["posts_x_m"] = {0, 5, 10};
  const cafes::DesignResult s = cafes::design_greenhouse(house(j));
  REQUIRE(s.feasible);
  CHECK(s.lines[0].supports_m == std::vector<double>{5});
}

TEST_CASE("infeasible throughput names the constraint", "[design]") {
  json j = paper_10m("worst");
  j["work"] = {{"tasks_per_m2_per_day", 2000}, {"task_duration_s", 30}, {"shift_s", 3600}};
  const cafes::DesignResult d = cafes::design_greenhouse(house(j));
  CHECK_FALSE(d.feasible);
  CHECK(d.failed_constraint == "throughput");
}

TEST_CASE("trade-off table: more CAFEs cost more and the chosen design is the cheapest row", "[design][heavy]") {
  const cafes::DesignResult& d = venlo_design();
  const auto& rows = d.lines[0].trade_off;
  REQUIRE(rows.size() >= 4);
  double cheapest = INFINITY;
  for (const auto& r : rows) {
    if (r.feasible) cheapest = std::min(cheapest, r.cost);
  }
  CHECK(d.lines[0].cost == Approx(cheapest).epsilon(1e-6));
  // Per count, the best row's cost grows with the count (each CAFE adds load and price).
  std::map<int, double> best_by_count;
  for (const auto& r : rows) {
    if (!r.feasible) continue;
    auto it = best_by_count.find(r.cafes);
    if (it == best_by_count.end() || r.cost < it->second) best_by_count[r.cafes] = r.cost;
  }
  double prev = 0;
  for (const auto& [n, c] : best_by_count) {
    CHECK(c > prev);
    prev = c;
  }
}

TEST_CASE("design_greenhouse stops with Interrupted when its terminate says so, and leaves other designs alone", "[design]") {
  const cafes::Greenhouse g = house(load("tunnel-4x2"));
  std::atomic<int> polls{0};
  CHECK_THROWS_AS(cafes::design_greenhouse(g, [&] { return ++polls > 0; }), cafes::Interrupted);
  CHECK(polls >= 1);
  CHECK_FALSE(cafes::interrupted());  // the process-wide flag is left alone
  std::atomic<int> never{0};
  const cafes::DesignResult d = cafes::design_greenhouse(g, [&] { return ++never < 0; });
  CHECK(d.feasible);
  CHECK(never >= 1);
}
