// Large planning benchmark: 40 CAFEs, 4,000 tasks on a 200 m line (generated
// deterministically), planned, verified with the product's verifier; prints the time,
// the makespan, the lower bound and the gap.
//
//   build/bench_large [--time-limit S] [--seed N]
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cafes/core/splitmix64.hpp"
#include "tests/support/plan_check.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"

namespace {

using Gen = cafes::SplitMix64;

/// 40 CAFEs (0.3 m long, 5 m apart) on a 200 m greenhouse line at 0.5 m/s, 0.3 s
/// switch, 0.15 s engage delay, at most 20 on the moving strands; 4,000 tasks of
/// 5–30 s at uniform positions, 5 % cooperative pairs, 1 % carries of up to 5 m,
/// 20 % with release times, 5 % after a nearby earlier task.
cafes::Scenario large_scenario() {
  Gen g{20260101};
  cafes::Scenario s;
  s.name = "large-40x4000";
  s.rig.name = "greenhouse-200m";
  s.rig.span_m = 200;
  s.rig.travel_min_m = 0.5;
  s.rig.travel_max_m = 199.5;
  s.rig.min_gap_m = 0.05;
  s.rig.drive.speed_mps = 0.5;
  s.rig.drive.max_clamped = 20;
  s.rig.clamp.switch_time_s = 0.3;
  s.rig.clamp.engage_delay_s = 0.15;
  s.rig.cables.stiffness_N_per_m = 18148.5;
  s.rig.cables.EA_N = 27222.75;
  for (int c = 0; c < 40; ++c) {
    cafes::CafeSpec cs;
    cs.id = "c" + std::to_string(c + 1);
    cs.position_m = 2.5 + 5.0 * c;
    cs.length_m = 0.3;
    s.cafes.push_back(cs);
  }
  for (int j = 0; j < 4000; ++j) {
    cafes::TaskSpec t;
    t.id = "t" + std::to_string(j + 1);
    t.position_m = std::round(g.uniform(1.5, 198.5) * 100) / 100;
    t.duration_s = std::round(g.uniform(5, 30));
    const int kind = g.below(100);
    if (kind < 5) {
      t.crew = 2;
      t.separation_m = 0.6;
    } else if (kind < 6) {
      t.kind = cafes::TaskKind::carry;
      t.crew = 2;
      t.separation_m = 0.6;
      t.to_m = std::round(std::clamp(t.position_m + g.uniform(-5, 5), 1.5, 198.5) * 100) / 100;
      if (std::abs(t.to_m - t.position_m) < 0.5) t.to_m = t.position_m + (t.position_m < 100 ? 1 : -1);
      t.place_duration_s = 5;
      t.payload_kg = 0.5;
    }
    if (g.below(100) < 20) t.release_s = std::round(g.uniform(0, 600));
    if (j > 0 && g.below(100) < 5) t.after = {j - 1 - g.below(std::min(j, 20))};
    s.tasks.push_back(t);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  double limit = 8.0;
  unsigned long long seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--time-limit" && i + 1 < argc) limit = std::atof(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else {
      std::fprintf(a == "--help" ? stdout : stderr, "usage: bench_large [--time-limit S] [--seed N]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  const cafes::Scenario sc = large_scenario();
  cafes::PlanOptions opt;
  opt.time_limit_s = limit;
  opt.seed = seed;
  const auto t0 = std::chrono::steady_clock::now();
  const cafes::PlanResult r = cafes::plan(sc, opt);
  const double t_plan = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.status != cafes::PlanStatus::optimal && r.status != cafes::PlanStatus::feasible) {
    std::printf("no schedule: %s (%s)\n", cafes::to_string(r.status), r.reason.c_str());
    return 1;
  }
  const auto t1 = std::chrono::steady_clock::now();
  const auto violations = cafes::verify_schedule(sc, cafes::build_schedule(sc, r));
  const double t_verify = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  int switches = 0;
  for (const auto& c : r.commands) switches += static_cast<int>(c.size());
  std::printf("large: %zu CAFEs, %zu tasks, %.0f m line\n", sc.cafes.size(), sc.tasks.size(), sc.rig.span_m);
  std::printf("  plan     %.2f s (%lld evaluations), status %s\n", t_plan, r.evaluations, cafes::to_string(r.status));
  std::printf("  makespan %.2f s, lower bound %.2f s, gap %.2f %%\n", r.makespan_s, r.lower_bound_s,
              100 * (r.makespan_s - r.lower_bound_s) / r.makespan_s);
  std::printf("  clamp commands %d\n", switches);
  std::printf("  verify   %.2f s: %zu violation(s)%s\n", t_verify, violations.size(),
              violations.empty() ? "" : (" — first: " + violations[0].rule + ": " + violations[0].message).c_str());
  std::printf("  total    %.2f s\n", t_plan + t_verify);
  return violations.empty() ? 0 : 1;
}
