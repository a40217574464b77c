// The exact mode (planner/motion/engine/exact.*): on tiny random QCSP-like scenarios its optimum
// is the brute-force optimum of tests/support/brute_force.cpp (which checks the pairwise model it
// rests on both ways: a lower value would be a schedule the rules forbid, a higher one a
// schedule the model misses); on QCSP instances it never goes below a published optimum, and
// the planner says `optimal` for what it proves.
#include <catch2/catch.hpp>

#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "cafes/core/splitmix64.hpp"
#include "cafes/planner/motion/engine/exact.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "tests/support/brute_force.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/plan_check.hpp"
#include "tests/support/qcsp_instance.hpp"
#include "tests/support/random_instances.hpp"

using namespace cafes;

namespace {

/// One to three CAFEs, single-CAFE visits, no switch time, unlimited drive (the class the exact
/// mode covers); integral data at speed 1, close dwells, ready times, engage delay, zones,
/// fixed CAFEs, releases and precedence.
Scenario qcsp_like_scenario(std::uint64_t seed) {
  SplitMix64 g{seed * 6151 + 29};
  Scenario s;
  s.name = "qcsp-like-" + std::to_string(seed);
  const int n = g.in(1, 3);
  const int L = g.in(4, 7);
  s.rig.travel_min_m = 0;
  s.rig.travel_max_m = L;
  s.rig.span_m = L;
  s.rig.min_gap_m = g.in(1, 2);
  s.rig.drive.speed_mps = 1;
  s.rig.drive.max_clamped.reset();
  s.rig.clamp.switch_time_s = 0;
  s.rig.clamp.engage_delay_s = g.chance(0.25) ? 1 : 0;
  const int gap = static_cast<int>(s.rig.min_gap_m);
  int lo = 0;
  for (int c = 0; c < n; ++c) {
    const int room = L - (n - 1 - c) * gap;
    if (lo > room) break;
    CafeSpec cs;
    cs.id = "c" + std::to_string(c);
    cs.position_m = g.in(lo, std::max(lo, std::min(room, lo + 2)));
    cs.ready_s = g.chance(0.2) ? 1 : 0;
    s.cafes.push_back(cs);
    lo = static_cast<int>(cs.position_m) + gap;
  }
  const int nc = static_cast<int>(s.cafes.size());
  if (nc >= 2 && g.chance(0.2)) {
    const int c = g.in(0, nc - 1);
    s.cafes[c].has_zone = true;
    s.cafes[c].zone_min_m = c == 0 ? 0 : s.cafes[c].position_m - 1;
    s.cafes[c].zone_max_m = c == nc - 1 ? L : s.cafes[c].position_m + 2;
  }
  const int m = g.in(2, nc == 3 ? 5 : 6);
  const int centre = g.in(0, L);
  for (int j = 0; j < m; ++j) {
    TaskSpec t;
    t.id = "t" + std::to_string(j);
    t.position_m = g.chance(0.5) ? std::max(0, std::min(L, centre + g.in(-2, 2))) : g.in(0, L);
    t.duration_s = g.in(1, 3);
    if (nc >= 2 && g.chance(0.1)) t.cafes = {g.in(0, nc - 1)};
    if (g.chance(0.2)) t.release_s = g.in(1, 3);
    if (j > 0 && g.chance(0.2)) t.after = {g.in(0, j - 1)};
    s.tasks.push_back(t);
  }
  return s;
}

engine::ExactResult solve_exactly(const engine::Problem& p, double incumbent) {
  const engine::Bounds base = engine::lower_bounds(p);
  return engine::exact_search(p, base, incumbent, base.lower_bound_s, [](long long) { return false; });
}

}  // namespace

TEST_CASE("exact mode: the optimum of tiny QCSP-like scenarios is the brute-force optimum", "[exact][brute]") {
  int compared = 0, found = 0;
  const int seeds = test::random_instances(40);
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(seeds); ++seed) {
    const Scenario sc = qcsp_like_scenario(seed);
    const engine::CompileResult cr = engine::compile(sc, 0);
    if (cr.infeasible) continue;
    REQUIRE(engine::exact_applies(cr.problem));
    const double opt = brute::optimum_makespan(sc, 80);
    if (opt < 0) continue;
    const engine::ExactResult r = solve_exactly(cr.problem, std::numeric_limits<double>::infinity());
    INFO(sc.name << ": brute force " << opt << ", exact " << r.makespan_s << " (complete " << r.complete << ", "
                 << r.nodes << " nodes)");
    REQUIRE(r.complete);
    REQUIRE(r.found);
    CHECK(r.makespan_s == Approx(opt).margin(1e-9));
    CHECK(r.lower_bound_s == Approx(opt).margin(1e-9));
    // against an incumbent at the optimum it finds nothing better and proves it
    const engine::ExactResult again = solve_exactly(cr.problem, opt);
    CHECK(again.complete);
    CHECK_FALSE(again.found);
    CHECK(again.lower_bound_s == Approx(opt).margin(1e-9));
    ++compared;
    found += engine::optimum_grid_s(cr.problem) > 0;
  }
  CHECK(2 * compared >= seeds);
  CHECK(found == compared);  // integral data: the optimum grid is known on every one
}

TEST_CASE("exact mode: the planner proves small QCSP instances optimal, never below the published optimum",
          "[exact][qcsp]") {
  std::ifstream csv(test::source_path("data/benchmarks/qcsp/best_known.csv"));
  std::string line;
  std::getline(csv, line);
  int proven = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string tok; std::getline(ss, tok, ',');) f.push_back(tok);
    if (f[0].rfind("A/n010_", 0) != 0 || f[0] == "A/n020_q2_10.txt") continue;
    const double best = std::stod(f[7]);
    const Scenario sc =
        qcsp::to_scenario(qcsp::read_instance(test::source_path("data/benchmarks/qcsp/" + f[0])), f[0]);
    PlanOptions po;
    po.time_limit_s = 600;
    po.effort = 0.5;
    const PlanResult r = plan(sc, po);
    INFO(f[0] << ": published optimum " << best << ", planner " << r.makespan_s << " (" << to_string(r.status)
              << "), bound " << r.lower_bound_s);
    REQUIRE((r.status == PlanStatus::optimal || r.status == PlanStatus::feasible));
    CHECK(check::check_plan(sc, r).empty());
    CHECK(r.lower_bound_s <= best + 1e-9);
    CHECK(r.makespan_s >= best - 1e-9);
    if (r.status == PlanStatus::optimal) {
      CHECK(r.makespan_s == Approx(best).margin(1e-9));
      ++proven;
    }
  }
  CHECK(proven >= 8);
}
