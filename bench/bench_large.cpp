// Large planning benchmark: n CAFEs, m tasks on a 5·n m line (tests/support/large_scenario.hpp,
// generated deterministically; default 40 × 4,000 on 200 m), loaded from its scenario
// document like `cafes plan` loads it, planned, built into the schedule document,
// verified with the product's verifier; prints the time of each step, the makespan,
// the lower bound, the gap and the peak memory.
//
//   build/bench_large [--cafes N] [--tasks M] [--time-limit S] [--seed N]
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cafes/core/json_view.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/large_scenario.hpp"

namespace {
double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

int main(int argc, char** argv) {
  int cafes = 40, tasks = 4000;
  double limit = 8.0;
  unsigned long long seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cafes" && i + 1 < argc) cafes = std::atoi(argv[++i]);
    else if (a == "--tasks" && i + 1 < argc) tasks = std::atoi(argv[++i]);
    else if (a == "--time-limit" && i + 1 < argc) limit = std::atof(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else {
      std::fprintf(a == "--help" ? stdout : stderr,
                   "usage: bench_large [--cafes N] [--tasks M] [--time-limit S] [--seed N]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  const nlohmann::json doc = cafes::test::large_scenario_json(cafes, tasks);
  const std::string text = doc.dump();
  auto t = std::chrono::steady_clock::now();
  const cafes::Scenario sc = cafes::scenario_from_json(cafes::JsonView(nlohmann::json::parse(text), "large"));
  const double t_load = since(t);
  cafes::PlanOptions opt;
  opt.time_limit_s = limit;
  opt.seed = seed;
  t = std::chrono::steady_clock::now();
  const cafes::PlanResult r = cafes::plan(sc, opt);
  const double t_plan = since(t);
  if (r.status != cafes::PlanStatus::optimal && r.status != cafes::PlanStatus::feasible) {
    std::printf("no schedule: %s (%s)\n", cafes::to_string(r.status), r.reason.c_str());
    return 1;
  }
  t = std::chrono::steady_clock::now();
  const cafes::Schedule s = cafes::build_schedule(sc, r);
  const double t_build = since(t);
  t = std::chrono::steady_clock::now();
  const auto violations = cafes::verify_schedule(sc, s);
  const double t_verify = since(t);
  t = std::chrono::steady_clock::now();
  const std::size_t bytes = cafes::schedule_to_json(s).dump(1).size();
  const double t_json = since(t);
  int switches = 0;
  for (const auto& c : r.commands) switches += static_cast<int>(c.size());
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("large: %zu CAFEs, %zu tasks, %.0f m line, time limit %.2f s\n", sc.cafes.size(), sc.tasks.size(),
              sc.rig.span_m, limit);
  std::printf("  load     %.2f s (parse and validate the document)\n", t_load);
  std::printf("  plan     %.2f s (%lld evaluations), status %s, stopped: %s\n", t_plan, r.evaluations,
              cafes::to_string(r.status), cafes::to_string(r.stopped));
  std::printf("  makespan %.2f s, lower bound %.2f s, gap %.2f %%\n", r.makespan_s, r.lower_bound_s,
              100 * (r.makespan_s - r.lower_bound_s) / r.makespan_s);
  std::printf("  clamp commands %d\n", switches);
  std::printf("  schedule %.2f s (document with sag), json %.2f s (%.1f MB)\n", t_build, t_json, bytes / 1e6);
  std::printf("  verify   %.2f s: %zu violation(s)%s\n", t_verify, violations.size(),
              violations.empty() ? "" : (" — first: " + violations[0].rule + ": " + violations[0].message).c_str());
  std::printf("  total    %.2f s, peak memory %.0f MB\n", t_load + t_plan + t_build + t_verify + t_json,
              ru.ru_maxrss / 1024.0);
  return violations.empty() ? 0 : 1;
}
