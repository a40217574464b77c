// QCSP benchmark (Meisel & Bierwirth 2011, sets A–C): plans every instance as a CAFE
// scenario document (the translation of data/benchmarks/qcsp/README.md, loaded like
// `cafes plan` loads it), verifies each schedule with the product's verifier, prints per-instance and per-set gap to the proven
// optimum and the time per instance.
//
//   build/bench_qcsp [--set A|B|C] [--only SUBSTRING] [--time-limit S] [--seed N] [--quiet]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/plan_check.hpp"
#include "tests/support/qcsp_instance.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"

int main(int argc, char** argv) {
  std::string set_filter, only;
  double limit = 2.0;
  unsigned long long seed = 1;
  bool quiet = false, dump = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) set_filter = argv[++i];
    else if (a == "--only" && i + 1 < argc) only = argv[++i];
    else if (a == "--time-limit" && i + 1 < argc) limit = std::atof(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--quiet") quiet = true;
    else if (a == "--dump") dump = true;
    else {
      std::fprintf(a == "--help" ? stdout : stderr,
                   "usage: bench_qcsp [--set A|B|C] [--only SUBSTRING] [--time-limit S] [--seed N] [--quiet]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  const std::string dir = std::string(CAFES_SOURCE_DIR) + "/data/benchmarks/qcsp/";
  std::ifstream csv(dir + "best_known.csv");
  std::string line;
  std::getline(csv, line);
  struct Agg {
    int count = 0, optimal = 0, proven = 0, failed = 0, below = 0;
    double gap_sum = 0, gap_max = 0, time_sum = 0, time_max = 0;
  };
  std::map<std::string, Agg> agg;
  Agg all;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string tok; std::getline(ss, tok, ',');) f.push_back(tok);
    if (f.size() < 9) continue;
    const std::string file = f[0], set = f[1];
    const double best = std::stod(f[7]), best_uni = std::stod(f[8]);
    if (!set_filter.empty() && set != set_filter) continue;
    if (!only.empty() && file.find(only) == std::string::npos) continue;
    // the path `cafes plan` takes: the scenario document, loaded and validated
    const nlohmann::json doc = cafes::qcsp::to_scenario_json(cafes::qcsp::read_instance(dir + file), "qcsp-" + file);
    const cafes::Scenario sc = cafes::scenario_from_json(cafes::JsonView(doc, file));
    cafes::PlanOptions opt;
    opt.time_limit_s = limit;
    opt.seed = seed;
    const auto t0 = std::chrono::steady_clock::now();
    const cafes::PlanResult r = cafes::plan(sc, opt);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool ok = r.status == cafes::PlanStatus::optimal || r.status == cafes::PlanStatus::feasible;
    std::vector<std::string> problems;
    if (!ok) problems.push_back("no schedule: " + r.reason);
    else {
      // the product's verifier on the schedule document, and the bench's own check
      for (const cafes::Violation& v : cafes::verify_schedule(sc, cafes::build_schedule(sc, r)))
        problems.push_back(v.rule + ": " + v.message);
      for (const std::string& s : cafes::check::check_plan(sc, r)) problems.push_back(s);
    }
    const double gap = ok ? (r.makespan_s - best) / best * 100 : INFINITY;
    if (!quiet || !problems.empty())
      std::printf("%-22s best %6.0f uni %6.0f  got %8.2f  lb %8.2f  gap %6.3f%%  %5.2fs  %s%s\n", file.c_str(), best,
                  best_uni, r.makespan_s, r.lower_bound_s, gap, secs, cafes::to_string(r.status),
                  problems.empty() ? "" : ("  INVALID: " + problems[0]).c_str());
    if (dump) {
      std::printf("assign");
      for (const auto& t : r.tasks) std::printf(" %d", t.cafes.empty() ? -1 : t.cafes[0]);
      std::printf("\nstart");
      for (const auto& t : r.tasks) std::printf(" %.6f", t.start_s);
      std::printf("\n");
    }
    for (Agg* a : {&agg[set], &all}) {
      ++a->count;
      if (!problems.empty()) {
        ++a->failed;
        continue;
      }
      if (r.makespan_s < best - 1e-6) {
        // a checked schedule shorter than the published optimum: the instance file is
        // not the one that optimum was computed for (see the README); not counted
        ++a->below;
        continue;
      }
      a->gap_sum += gap;
      a->gap_max = std::max(a->gap_max, gap);
      a->time_sum += secs;
      a->time_max = std::max(a->time_max, secs);
      if (r.makespan_s <= best + 1e-6) ++a->optimal;
      if (r.status == cafes::PlanStatus::optimal) ++a->proven;
    }
    std::fflush(stdout);
  }
  std::printf("\nset  instances  invalid  below-ref  compared  at-optimum  proven  mean-gap  worst-gap  mean-time  max-time\n");
  auto row = [](const char* name, const Agg& a) {
    const int cmp = std::max(1, a.count - a.failed - a.below);
    std::printf("%-4s %9d  %7d  %9d  %8d  %10d  %6d  %7.3f%%  %8.3f%%  %8.3fs  %7.3fs\n", name, a.count, a.failed,
                a.below, a.count - a.failed - a.below, a.optimal, a.proven, a.gap_sum / cmp, a.gap_max,
                a.time_sum / cmp, a.time_max);
  };
  for (auto& [name, a] : agg) row(name.c_str(), a);
  row("all", all);
  std::printf("below-ref: checked schedules shorter than the published optimum (the instance file differs from the\n"
              "one the optimum was computed for); they are left out of the gap figures.\n");
  return all.failed > 0 ? 1 : 0;
}
