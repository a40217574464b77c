// Tiny random scenarios: the planner's makespan equals the exact optimum of the
// brute-force search in tests/support/brute_force.cpp; its bound never exceeds it.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>

#include "cafes/core/splitmix64.hpp"
#include "tests/support/plan_check.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "tests/support/brute_force.hpp"
#include "tests/support/random_instances.hpp"

using namespace cafes;

namespace {

using Gen = cafes::SplitMix64;

/// Integral data, speed 1: the brute force is exact for these.
Scenario tiny_scenario(std::uint64_t seed) {
  Gen g{seed * 7919 + 17};
  Scenario s;
  s.name = "tiny-" + std::to_string(seed);
  const int n = g.in(1, 3);
  const int L = g.in(5, 7);
  s.rig.travel_min_m = 0;
  s.rig.travel_max_m = L;
  s.rig.span_m = L;
  s.rig.min_gap_m = g.in(1, 2);
  s.rig.drive.speed_mps = 1;
  s.rig.drive.max_clamped.reset();
  if (n >= 2 && g.chance(0.3)) s.rig.drive.max_clamped = 1;
  s.rig.clamp.switch_time_s = g.in(0, 1);
  s.rig.clamp.engage_delay_s = g.chance(0.3) ? 1 : 0;
  // start positions: spread over the line, at least the gap apart
  const int gap = static_cast<int>(s.rig.min_gap_m);
  int lo = 0;
  for (int c = 0; c < n; ++c) {
    const int room = L - (n - 1 - c) * gap;
    const int x = g.in(lo, std::max(lo, std::min(room, lo + 2)));
    CafeSpec cs;
    cs.id = "c" + std::to_string(c);
    cs.position_m = x;
    cs.ready_s = g.chance(0.2) ? 1 : 0;
    s.cafes.push_back(cs);
    lo = x + gap;
  }
  if (lo - gap > L) s.cafes.resize(1);  // could not place them all
  const int nc = static_cast<int>(s.cafes.size());
  if (nc >= 2 && g.chance(0.3)) {
    const int c = g.in(0, nc - 1);
    s.cafes[c].has_zone = true;
    s.cafes[c].zone_min_m = c == 0 ? 0 : s.cafes[c].position_m - 1;
    s.cafes[c].zone_max_m = c == nc - 1 ? L : s.cafes[c].position_m + 2;
  }
  const int maxm = nc == 3 ? 5 : nc == 2 ? 6 : 7;
  const int m = g.in(2, maxm);
  for (int j = 0; j < m; ++j) {
    TaskSpec t;
    t.id = "t" + std::to_string(j);
    t.position_m = g.in(0, L);
    t.duration_s = g.in(1, 3);
    if (nc >= 2 && g.chance(0.2)) {
      t.crew = 2;
      t.separation_m = 2 * g.in(1, 2);
      if (t.separation_m < s.rig.min_gap_m) t.separation_m = 2;
      t.position_m = g.in(static_cast<int>(t.separation_m / 2), L - static_cast<int>(t.separation_m / 2));
    } else if (nc >= 2 && g.chance(0.15)) {
      t.cafes = {g.in(0, nc - 1)};
    }
    if (g.chance(0.25)) t.release_s = g.in(1, 3);
    if (j > 0 && g.chance(0.2)) t.after = {g.in(0, j - 1)};
    s.tasks.push_back(t);
  }
  return s;
}

}  // namespace

// Seeds 1–200 all agree (checked by widening the loop); the suite runs the first 60 to stay fast
// (15 in the sanitizer build).
TEST_CASE("tiny random scenarios: the planner finds the brute-force optimum", "[engine][brute]") {
  int compared = 0, infeasible = 0;
  const int seeds = cafes::test::random_instances(60);
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(seeds); ++seed) {
    const Scenario sc = tiny_scenario(seed);
    const double opt = brute::optimum_makespan(sc, 90);
    PlanOptions po;
    po.time_limit_s = 600;
    po.effort = 0.02;
    const PlanResult r = plan(sc, po);
    INFO("seed " << seed << ": brute force " << opt << ", planner " << r.makespan_s << " (" << to_string(r.status)
                 << " " << r.reason << "), bound " << r.lower_bound_s);
    if (opt < 0) {
      CHECK(r.status == PlanStatus::infeasible);
      ++infeasible;
      continue;
    }
    REQUIRE((r.status == PlanStatus::optimal || r.status == PlanStatus::feasible));
    const auto bad = check::check_plan(sc, r);
    for (const auto& b : bad) UNSCOPED_INFO(b);
    CHECK(bad.empty());
    CHECK(r.makespan_s == Approx(opt).margin(1e-9));
    CHECK(r.lower_bound_s <= opt + 1e-9);
    ++compared;
  }
  CHECK(3 * compared >= 2 * seeds);
}

