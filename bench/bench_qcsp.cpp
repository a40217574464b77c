// QCSP benchmark (Meisel & Bierwirth 2011, sets A–C): plans every instance as a CAFE
// scenario document (the translation of data/benchmarks/qcsp/README.md, loaded like
// `cafes plan` loads it), verifies each schedule with the product's verifier and the bench's
// own check and its lower bound against the published optimum (a bound above it counts as
// invalid), and prints, per time limit, the gap to the proven optimum over the instances whose
// file matches its published optimum (mean, worst, at the optimum, proven optimal by the
// planner's own bound) and the time per instance.
//
//   build/bench_qcsp [--time-limits 0.25,1,2,10] [--set A|B|C] [--only SUBSTRING] [--every K]
//                    [--seed N] [--threads N] [--quiet] [--bounds]
//
// --every K plans every K-th instance only (a documented subset for the long limits);
// --bounds prints each instance's lower bounds against the optimum, without planning.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cafes/core/json_view.hpp"
#include "cafes/planner/motion/engine/bounds.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "bench/bench_args.hpp"
#include "tests/support/plan_check.hpp"
#include "tests/support/qcsp_instance.hpp"

namespace {

struct Entry {
  std::string file, set;
  double best = 0, best_uni = 0;
  cafes::Scenario scenario;
};

struct Agg {
  int count = 0, optimal = 0, proven = 0, failed = 0, below = 0;
  double gap_sum = 0, gap_max = 0, bound_gap_sum = 0, time_sum = 0, time_max = 0;
};

void print_bounds(const std::vector<Entry>& entries) {
  int proven_by_bound = 0, compared = 0;
  double gap_sum = 0;
  std::printf("%-22s %6s %9s %9s %9s %9s %9s %9s %9s %9s\n", "instance", "best", "base", "workload", "interf", "split",
              "sequence", "assign", "bound", "gap");
  for (const Entry& e : entries) {
    const cafes::engine::CompileResult cr = cafes::engine::compile(e.scenario, 0);
    const cafes::engine::BoundParts b = cafes::engine::strong_bounds(cr.problem, cafes::engine::lower_bounds(cr.problem));
    const double gap = (e.best - b.lower_bound_s) / e.best * 100;
    std::printf("%-22s %6.0f %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %8.3f%%%s\n", e.file.c_str(), e.best, b.base_s,
                b.workload_s, b.interference_s, b.split_s, b.sequence_s, b.assignment_s, b.lower_bound_s, gap,
                b.lower_bound_s > e.best + 1e-6 ? "  ABOVE THE OPTIMUM" : "");
    ++compared;
    gap_sum += gap;
    if (b.lower_bound_s >= e.best - 1e-6) ++proven_by_bound;
  }
  std::printf("\n%d instances: bound reaches the optimum on %d, mean gap of the bound to the optimum %.3f %%\n", compared,
              proven_by_bound, gap_sum / std::max(1, compared));
}

}  // namespace

int main(int argc, char** argv) {
  std::string set_filter, only;
  std::vector<double> limits{2.0};
  unsigned long long seed = 1;
  int threads = cafes::hardware_plan_threads();  // as `cafes plan`
  int every = 1;
  bool quiet = false, bounds_only = false;
  CLI::App app{"plans every QCSP instance (sets A-C) per time limit and prints the gap to the published optima"};
  cafes::bench::add_plan_options(app, "--time-limits,--time-limit", limits, seed, threads);
  app.add_option("--set", set_filter, "one set only")->check(CLI::IsMember({"A", "B", "C"}));
  app.add_option("--only", only, "instances whose file name contains SUBSTRING");
  app.add_option("--every", every, "every K-th instance only")->check(CLI::Range(1, 1000));
  app.add_flag("--quiet", quiet, "the summary only");
  app.add_flag("--bounds", bounds_only, "each instance's lower bounds against its optimum, without planning");
  if (const auto rc = cafes::bench::parse_args(app, argc, argv)) return *rc;
  const std::string dir = std::string(CAFES_SOURCE_DIR) + "/data/benchmarks/qcsp/";
  std::ifstream csv(dir + "best_known.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<Entry> entries;
  for (int index = 0; std::getline(csv, line); ++index) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string tok; std::getline(ss, tok, ',');) f.push_back(tok);
    if (f.size() < 9) continue;
    Entry e;
    e.file = f[0];
    e.set = f[1];
    e.best = std::stod(f[7]);
    e.best_uni = std::stod(f[8]);
    if (!set_filter.empty() && e.set != set_filter) continue;
    if (!only.empty() && e.file.find(only) == std::string::npos) continue;
    if (index % every != 0) continue;
    // the path `cafes plan` takes: the scenario document, loaded and validated
    const nlohmann::json doc = cafes::qcsp::to_scenario_json(cafes::qcsp::read_instance(dir + e.file), "qcsp-" + e.file);
    e.scenario = cafes::scenario_from_json(cafes::JsonView(doc, e.file));
    entries.push_back(std::move(e));
  }
  if (bounds_only) {
    print_bounds(entries);
    return 0;
  }
  int failed = 0;
  for (const double limit : limits) {
    std::map<std::string, Agg> agg;
    Agg all;
    if (!quiet) std::printf("== time limit %g s\n", limit);
    for (const Entry& e : entries) {
      cafes::PlanOptions opt;
      opt.time_limit_s = limit;
      opt.seed = seed;
      opt.threads = threads;
      const auto t0 = std::chrono::steady_clock::now();
      const cafes::PlanResult r = cafes::plan(e.scenario, opt);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const bool ok = r.status == cafes::PlanStatus::optimal || r.status == cafes::PlanStatus::feasible;
      std::vector<std::string> problems;
      if (!ok) problems.push_back("no schedule: " + r.reason);
      else {
        for (const cafes::Violation& v : cafes::verify_schedule(e.scenario, cafes::build_schedule(e.scenario, r)))
          problems.push_back(v.rule + ": " + v.message);
        for (const std::string& s : cafes::check::check_plan(e.scenario, r)) problems.push_back(s);
      }
      const double gap = ok ? (r.makespan_s - e.best) / e.best * 100 : INFINITY;
      // a bound above the published optimum is a bug (counted as invalid), except on the files whose
      // optimum does not fit them (data/benchmarks/qcsp/README.md)
      if (ok && r.lower_bound_s > e.best + 1e-6 && r.makespan_s >= e.best - 1e-6 && e.file != "A/n040_q2_04.txt")
        problems.push_back("lower bound " + std::to_string(r.lower_bound_s) + " above the published optimum");
      if (!quiet || !problems.empty())
        std::printf("%-22s best %6.0f uni %6.0f  got %8.2f  lb %8.2f  gap %6.3f%%  %5.2fs  %s%s\n", e.file.c_str(), e.best,
                    e.best_uni, r.makespan_s, r.lower_bound_s, gap, secs, cafes::to_string(r.status),
                    problems.empty() ? "" : ("  INVALID: " + problems[0]).c_str());
      for (Agg* a : {&agg[e.set], &all}) {
        ++a->count;
        if (!problems.empty()) {
          ++a->failed;
          continue;
        }
        if (r.makespan_s < e.best - 1e-6) {
          // a checked schedule shorter than the published optimum: the instance file is
          // not the one that optimum was computed for (see the README); not counted
          ++a->below;
          continue;
        }
        a->gap_sum += gap;
        a->gap_max = std::max(a->gap_max, gap);
        a->bound_gap_sum += (e.best - r.lower_bound_s) / e.best * 100;
        a->time_sum += secs;
        a->time_max = std::max(a->time_max, secs);
        if (r.makespan_s <= e.best + 1e-6) ++a->optimal;
        if (r.status == cafes::PlanStatus::optimal) ++a->proven;
      }
      std::fflush(stdout);
    }
    failed += all.failed;
    std::printf("\ntime limit %g s, seed %llu, %d thread(s)%s\n", limit, seed, threads, every > 1 ? (", every " + std::to_string(every) + "th instance").c_str() : "");
    std::printf("set  instances  invalid  below-ref  compared  at-optimum  proven  mean-gap  worst-gap  bound-gap  mean-time  max-time\n");
    auto row = [](const char* name, const Agg& a) {
      const int cmp = a.count - a.failed - a.below;
      const int d = std::max(1, cmp);
      std::printf("%-4s %9d  %7d  %9d  %8d  %10d  %6d  %7.3f%%  %8.3f%%  %8.3f%%  %8.3fs  %7.3fs\n", name, a.count, a.failed,
                  a.below, cmp, a.optimal, a.proven, a.gap_sum / d, a.gap_max, a.bound_gap_sum / d, a.time_sum / d,
                  a.time_max);
    };
    for (auto& [name, a] : agg) row(name.c_str(), a);
    row("all", all);
    std::fflush(stdout);
  }
  std::printf("below-ref: checked schedules shorter than the published optimum (the instance file differs from the\n"
              "one the optimum was computed for); left out of the gap figures. proven: the planner's status is optimal\n"
              "(its lower bound reaches its makespan). bound-gap: mean (optimum - lower bound) / optimum.\n");
  return failed > 0 ? 1 : 0;
}
