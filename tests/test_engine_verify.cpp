// Random mid-size scenarios with every task kind and every rig rule switched on:
// each plan passes the product's verifier (planner/motion/verify.cpp) and the plan check (tests/support/plan_check.hpp).
#include <catch2/catch.hpp>

#include <cstdint>

#include "cafes/core/splitmix64.hpp"
#include "tests/support/bound_parts.hpp"
#include "tests/support/plan_check.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/random_instances.hpp"

using namespace cafes;

namespace {

using Gen = cafes::SplitMix64;

Scenario mixed_scenario(std::uint64_t seed, double stagger_s) {
  Gen g{seed * 104729 + 3};
  Scenario s;
  s.name = "mixed-" + std::to_string(seed);
  s.rig.span_m = 12;
  s.rig.travel_min_m = 0.5;
  s.rig.travel_max_m = 11.5;
  s.rig.min_gap_m = 0.05;
  s.rig.drive.speed_mps = 0.2;
  s.rig.drive.max_clamped = 2 + g.below(3);
  s.rig.clamp.switch_time_s = 0.3;
  s.rig.clamp.engage_delay_s = 0.15;
  s.rig.cables.stiffness_N_per_m = 18148.5;
  s.options.stagger_s = stagger_s;
  const int n = 2 + g.below(3);
  for (int c = 0; c < n; ++c) {
    CafeSpec cs;
    cs.id = "c" + std::to_string(c);
    cs.position_m = 1.0 + c * 10.0 / n;
    cs.length_m = 0.12;
    if (g.below(4) == 0) {
      cs.has_zone = true;
      cs.zone_min_m = std::max(0.5, cs.position_m - 5);
      cs.zone_max_m = std::min(11.5, cs.position_m + 6);
    }
    cs.ready_s = g.below(3) == 0 ? g.uniform(0, 2) : 0;
    s.cafes.push_back(cs);
  }
  const int m = 8 + g.below(8);
  for (int j = 0; j < m; ++j) {
    TaskSpec t;
    t.id = "t" + std::to_string(j);
    t.position_m = std::round(g.uniform(1.5, 10.5) * 100) / 100;
    t.duration_s = std::round(g.uniform(1, 6) * 10) / 10;
    const int kind = g.below(10);
    if (kind == 0) {
      t.crew = 2;
      t.separation_m = 0.3;
    } else if (kind == 1) {
      t.kind = TaskKind::carry;
      t.crew = 2;
      t.separation_m = 0.3;
      t.to_m = std::clamp(t.position_m + (g.below(2) ? 1.5 : -1.5), 1.5, 10.5);
      t.place_duration_s = 2;
      t.payload_kg = 0.3;
    } else if (kind == 2) {
      t.kind = TaskKind::mirror;
      t.crew = 2;
      t.duration_s = 0;
      t.from_separation_m = 0.4;
      t.to_separation_m = 1.2;
      if (g.below(2)) std::swap(t.from_separation_m, t.to_separation_m);
    }
    if (g.below(5) == 0) t.release_s = g.uniform(0, 10);
    if (j > 0 && g.below(5) == 0) t.after = {g.below(j)};
    s.tasks.push_back(t);
  }
  return s;
}

}  // namespace

TEST_CASE("plans of random scenarios with every task kind and rule pass the verifier", "[engine][verify]") {
  int planned = 0;
  const int seeds = cafes::test::random_instances(24);
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(seeds); ++seed) {
    const double stagger = seed % 2 ? 0.0 : 0.5;
    const Scenario sc = mixed_scenario(seed, stagger);
    PlanOptions opt;
    opt.time_limit_s = 600;  // a safety stop only: the work limit decides (sanitizer builds are slow)
    opt.effort = 0.05;
    opt.stagger_s = stagger;
    const PlanResult r = plan(sc, opt);
    INFO("seed " << seed << ": " << to_string(r.status) << " " << r.reason);
    if (r.status == PlanStatus::infeasible) {
      WARN("seed " << seed << " infeasible: " << r.reason);
      continue;
    }
    REQUIRE((r.status == PlanStatus::optimal || r.status == PlanStatus::feasible));
    ++planned;
    const auto violations = verify_schedule(sc, build_schedule(sc, r));
    for (const auto& v : violations) UNSCOPED_INFO(v.rule << " " << v.cafe << " " << v.task << " t=" << v.t_s << ": " << v.message);
    CHECK(violations.empty());
    const auto bad = check::check_plan(sc, r);
    for (const auto& b : bad) UNSCOPED_INFO(b);
    CHECK(bad.empty());
    // every bound held against this verified schedule's makespan (at least the optimum)
    for (const auto& [name, value] : test::bound_parts(sc, stagger)) {
      INFO(name << " bound " << value << ", verified makespan " << r.makespan_s);
      CHECK(value <= r.makespan_s + 1e-9);
    }
  }
  CHECK(4 * planned >= 3 * seeds);
}

TEST_CASE("the stagger keeps clamp-ons of different CAFEs apart", "[engine][verify]") {
  // two CAFEs that would both leave at once; with a stagger of 2 s the second waits
  Scenario s;
  s.name = "stagger";
  s.rig.span_m = 10;
  s.rig.travel_min_m = 0;
  s.rig.travel_max_m = 10;
  s.rig.min_gap_m = 0.5;
  s.rig.drive.speed_mps = 1;
  s.rig.drive.max_clamped.reset();
  s.rig.clamp.switch_time_s = 0.3;
  s.rig.clamp.engage_delay_s = 0;
  s.rig.cables.stiffness_N_per_m = 18148.5;
  for (int c = 0; c < 2; ++c) {
    CafeSpec cs;
    cs.id = "c" + std::to_string(c);
    cs.position_m = 2 + 4 * c;
    s.cafes.push_back(cs);
  }
  for (int c = 0; c < 2; ++c) {
    TaskSpec t;
    t.id = "t" + std::to_string(c);
    t.position_m = 3 + 4 * c;
    t.duration_s = 1;
    t.cafes = {c};
    s.tasks.push_back(t);
  }
  PlanOptions opt;
  opt.time_limit_s = 600;
  opt.effort = 0.02;
  const PlanResult free = plan(s, opt);
  CHECK(free.makespan_s == Approx(2.0));
  s.options.stagger_s = opt.stagger_s = 2.0;
  const PlanResult r = plan(s, opt);
  CHECK(r.makespan_s == Approx(4.0));  // one leaves at 0, the other at 2
  CHECK(verify_schedule(s, build_schedule(s, r)).empty());
  CHECK(r.status == PlanStatus::feasible);  // the bound does not know the stagger
}
