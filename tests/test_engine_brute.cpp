// Tiny random scenarios: the planner's makespan equals the exact optimum of the
// brute-force search in tests/support/brute_force.cpp (its bounds are tested against the
// same optimum in test_bounds.cpp).
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>

#include "cafes/core/splitmix64.hpp"
#include "tests/support/plan_check.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "tests/support/brute_force.hpp"
#include "tests/support/random_instances.hpp"
#include "tests/support/tiny_scenario.hpp"

using namespace cafes;

using cafes::test::tiny_scenario;

// Seeds 1–200 all agree (checked by widening the loop); the suite runs the first 60 to stay fast
// (15 in the sanitizer build).
TEST_CASE("tiny random scenarios: the planner finds the brute-force optimum", "[engine][brute][heavy]") {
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
    ++compared;
  }
  CHECK(3 * compared >= 2 * seeds);
}

