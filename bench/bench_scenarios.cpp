// The bundled scenarios (data/scenarios/*.json): for each time limit, plans every scenario
// as `cafes plan` does (loaded from its file), verifies the schedule with the product's
// verifier and prints its makespan, the lower bound, the gap and the status; then each
// lower bound on its own (engine/bounds.*), so one sees which one decides; then how well a warm
// start from each schedule (warm_start_from) gives it back.
//
//   build/bench_scenarios [--time-limits 0.25,1,2,10] [--only SUBSTRING] [--seed N] [--threads N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cafes/planner/motion/engine/bounds.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "bench/bench_args.hpp"

int main(int argc, char** argv) {
  std::string only;
  std::vector<double> limits{0.25, 1, 2, 10};
  unsigned long long seed = 1;
  int threads = cafes::hardware_plan_threads();  // as `cafes plan`
  CLI::App app{"plans every bundled scenario per time limit: makespan, bound and the bounds' parts"};
  cafes::bench::add_plan_options(app, "--time-limits", limits, seed, threads);
  app.add_option("--only", only, "scenarios whose file name contains SUBSTRING");
  if (const auto rc = cafes::bench::parse_args(app, argc, argv)) return *rc;
  std::vector<std::string> paths;
  for (const auto& e : std::filesystem::directory_iterator(std::string(CAFES_SOURCE_DIR) + "/data/scenarios"))
    if (e.path().extension() == ".json" && e.path().string().find(only) != std::string::npos)
      paths.push_back(e.path().string());
  std::sort(paths.begin(), paths.end());
  int invalid = 0;
  std::printf("seed %llu, %d search thread(s)\n", seed, threads);
  std::printf("%-30s %7s %10s %10s %8s %9s %s\n", "scenario", "limit s", "makespan s", "bound s", "gap", "time s",
              "status");
  std::vector<cafes::Scenario> scenarios;
  for (const std::string& path : paths) scenarios.push_back(cafes::load_scenario_file(path));
  for (double limit : limits)
    for (const cafes::Scenario& sc : scenarios) {
      cafes::PlanOptions opt;
      opt.time_limit_s = limit;
      opt.seed = seed;
      opt.threads = threads;
      opt.stagger_s = sc.options.stagger_s;
      const auto t0 = std::chrono::steady_clock::now();
      const cafes::PlanResult r = cafes::plan(sc, opt);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const bool ok = r.status == cafes::PlanStatus::optimal || r.status == cafes::PlanStatus::feasible;
      const std::size_t violations = ok ? cafes::verify_schedule(sc, cafes::build_schedule(sc, r)).size() : 0;
      invalid += !ok || violations > 0;
      std::printf("%-30s %7g %10.2f %10.2f %7.2f%% %9.2f %s%s\n", sc.name.c_str(), limit, r.makespan_s, r.lower_bound_s,
                  ok ? (r.makespan_s - r.lower_bound_s) / r.makespan_s * 100 : 0.0, secs, cafes::to_string(r.status),
                  violations ? "  INVALID" : "");
      std::fflush(stdout);
    }
  std::printf("\n%-30s %9s %9s %9s %9s %9s %9s %9s\n", "bounds (s), cumulative", "base", "workload", "drive", "interf",
              "split", "sequence", "assign");
  for (const cafes::Scenario& sc : scenarios) {
    const cafes::engine::CompileResult cr = cafes::engine::compile(sc, sc.options.stagger_s);
    if (cr.infeasible) continue;
    const cafes::engine::BoundParts b =
        cafes::engine::strong_bounds(cr.problem, cafes::engine::lower_bounds(cr.problem));
    std::printf("%-30s %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f\n", sc.name.c_str(), b.base_s, b.workload_s,
                b.drive_s, b.interference_s, b.split_s, b.sequence_s, b.assignment_s);
  }
  // a warm start from each schedule, evaluated only (the search stopped at once): the makespan it
  // gives against the schedule's, with and without the schedule's start times
  std::printf("\n%-30s %-14s %s\n", "warm start from the schedule", "start times", "(effort 0.05, 0.3, 1 x seeds 1-6): "
              "same / longer / shorter, most longer s");
  for (const cafes::Scenario& sc : scenarios) {
    struct Count {
      int same = 0, longer = 0, shorter = 0;
      double worst = 0;
    } count[2];  // [0]: start times given, [1]: left out
    for (const double effort : {0.05, 0.3, 1.0})
      for (std::uint64_t s = 1; s <= 6; ++s) {
        cafes::PlanOptions opt;
        opt.time_limit_s = 600;
        opt.effort = effort;
        opt.seed = s;
        opt.stagger_s = sc.options.stagger_s;
        const cafes::PlanResult r = cafes::plan(sc, opt);
        if (r.status != cafes::PlanStatus::optimal && r.status != cafes::PlanStatus::feasible) continue;
        cafes::PlanOptions again = opt;
        again.warm_start = cafes::warm_start_from(cafes::build_schedule(sc, r));
        again.terminate = [] { return true; };
        for (int v = 0; v < 2; ++v) {
          Count& c = count[v];
          if (v == 1)
            for (cafes::WarmStart::Cafe& w : again.warm_start->cafes) w.start_s.clear();
          const double d = cafes::plan(sc, again).makespan_s - r.makespan_s;
          if (std::abs(d) <= 1e-9) ++c.same;
          else if (d > 0) ++c.longer, c.worst = std::max(c.worst, d);
          else ++c.shorter;
        }
      }
    for (int v = 0; v < 2; ++v)
      std::printf("%-30s %-14s %d / %d / %d, %.2f\n", sc.name.c_str(), v == 0 ? "given" : "left out", count[v].same,
                  count[v].longer, count[v].shorter, count[v].worst);
    std::fflush(stdout);
  }
  return invalid > 0 ? 1 : 0;
}
