// Large planning benchmark: n CAFEs, m tasks on a 5·n m line (tests/support/large_scenario.hpp,
// generated deterministically; default 40 × 4,000 on 200 m), loaded from its scenario
// document like `cafes plan` loads it, planned once per time limit, built into the schedule
// document, verified with the product's verifier. Prints per limit the time of each step —
// the bounds (until the search starts), the whole of plan() against its limit, building,
// verifying, writing the JSON — the makespan, the lower bound, the gap and the peak memory.
// Then, per limit, `cafes verify SCENARIO SCHEDULE` on the two documents written to files (the
// executable's wall and CPU time and peak memory, and in-process its steps: reading the
// scenario, the schedule, verifying).
// `--write FILE` also writes the scenario document, so that `cafes plan FILE --time-limit S`
// can be timed as a whole (there --time-limit covers loading, search, verification and writing).
// `--verify SCENARIO SCHEDULE` times only `cafes verify` (and its steps) on two given documents,
// `--repeat N` times (e.g. the scenario written by --write and the schedule `cafes plan` wrote).
//
//   build/bench_large [--cafes N] [--tasks M] [--time-limit S[,S...]] [--seed N] [--threads N] [--write FILE]
//   build/bench_large --verify SCENARIO SCHEDULE [--repeat N]
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "cafes/core/json_view.hpp"
#include "cafes/core/output.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "bench/bench_args.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/large_scenario.hpp"

namespace {
double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// `cafes verify SCENARIO SCHEDULE` (the executable: wall and CPU time, peak memory) on two
/// documents, and in-process the steps it takes: reading the scenario, reading the schedule, verifying.
void time_verify_files(const std::string& scenario, const std::string& schedule) {
  rusage before{};
  getrusage(RUSAGE_CHILDREN, &before);
  auto t = std::chrono::steady_clock::now();
  const cafes::test::CliResult cli = cafes::test::run_cafes({"verify", scenario, schedule, "--quiet"});
  const double t_cli = since(t);
  rusage after{};
  getrusage(RUSAGE_CHILDREN, &after);
  auto seconds = [](const timeval& tv) { return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec); };
  const double cpu = seconds(after.ru_utime) + seconds(after.ru_stime) - seconds(before.ru_utime) -
                     seconds(before.ru_stime);
  t = std::chrono::steady_clock::now();
  const cafes::Scenario sc = cafes::load_scenario_file(scenario);
  const double t_scenario = since(t);
  t = std::chrono::steady_clock::now();
  const cafes::Schedule read = cafes::load_schedule_file(schedule);
  const double t_schedule = since(t);
  t = std::chrono::steady_clock::now();
  const std::size_t violations = cafes::verify_schedule(sc, read).size();
  const double t_verify = since(t);
  // (the children's peak is the largest of any child so far: this one's when it is the largest)
  std::printf("        cafes verify %.2f s wall, %.2f s CPU, peak %.0f MB (exit %d); its steps: read scenario %.2f s,"
              " read schedule %.2f s, verify %.2f s (%zu violations)\n",
              t_cli, cpu, after.ru_maxrss / 1024.0, cli.exit_code, t_scenario, t_schedule, t_verify, violations);
  std::fflush(stdout);
}

/// time_verify_files() on the scenario text and the schedule written to temporary files.
void time_verify_command(const std::string& scenario_text, const cafes::Schedule& s) {
  const std::string dir = cafes::test::temp_dir();
  const std::string scenario = dir + "/scenario.json", schedule = dir + "/schedule.json";
  cafes::test::write_file(scenario, scenario_text);
  cafes::test::write_file(schedule, cafes::json_text(cafes::schedule_to_json(s), 1));
  time_verify_files(scenario, schedule);
  std::remove(scenario.c_str());
  std::remove(schedule.c_str());
  std::remove(dir.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  int cafes = 40, tasks = 4000;
  std::vector<double> limits{8.0};
  unsigned long long seed = 1;
  int threads = cafes::hardware_plan_threads();  // as `cafes plan`
  std::string write;
  int repeat = 1;
  std::vector<std::string> verify_files;
  CLI::App app{"plans the generated large scenario per time limit, builds, verifies and writes its schedule; "
               "or, with --verify, times `cafes verify` on two documents"};
  app.add_option("--cafes", cafes, "CAFEs (5 m apart on a line of 5 m each)")->check(CLI::Range(1, 10000));
  app.add_option("--tasks", tasks, "tasks")->check(CLI::Range(1, 100000));
  cafes::bench::add_plan_options(app, "--time-limit", limits, seed, threads);
  app.add_option("--write", write, "also write the scenario document to FILE");
  app.add_option("--verify", verify_files, "time `cafes verify SCENARIO SCHEDULE` only")->expected(2);
  app.add_option("--repeat", repeat, "runs of --verify")->check(CLI::Range(1, 1000));
  if (const auto rc = cafes::bench::parse_args(app, argc, argv)) return *rc;
  if (!verify_files.empty()) {
    const std::string& verify_scenario = verify_files[0];
    const std::string& verify_schedule = verify_files[1];
    std::printf("%s, %s\n", verify_scenario.c_str(), verify_schedule.c_str());
    for (int i = 0; i < repeat; ++i) time_verify_files(verify_scenario, verify_schedule);
    return 0;
  }
  const nlohmann::json doc = cafes::test::large_scenario_json(cafes, tasks);
  const std::string text = doc.dump();
  if (!write.empty()) std::ofstream(write) << text << "\n";
  auto t = std::chrono::steady_clock::now();
  const cafes::Scenario sc = cafes::scenario_from_json(cafes::JsonView(nlohmann::json::parse(text), "large"));
  const double t_load = since(t);
  std::printf("large: %zu CAFEs, %zu tasks, %.0f m line; load %.2f s (parse and validate the document); %d search thread(s)\n",
              sc.cafes.size(), sc.tasks.size(), sc.rig.span_m, t_load, threads);
  std::printf("%7s %7s %7s %7s %6s %11s %10s %10s %7s %8s %7s %7s %7s\n", "limit", "bounds", "plan", "over", "evals",
              "stopped", "makespan", "bound", "gap", "schedule", "json", "verify", "issues");
  int failed = 0;
  for (const double limit : limits) {
    cafes::PlanOptions opt;
    opt.time_limit_s = limit;
    opt.seed = seed;
    opt.threads = threads;
    double t_bounds = -1;  // the first progress report comes when the search starts
    opt.on_progress = [&](const cafes::PlanProgress& p) {
      if (t_bounds < 0) t_bounds = p.elapsed_s;
    };
    opt.progress_interval_s = 1e9;
    t = std::chrono::steady_clock::now();
    const cafes::PlanResult r = cafes::plan(sc, opt);
    const double t_plan = since(t);
    if (r.status != cafes::PlanStatus::optimal && r.status != cafes::PlanStatus::feasible) {
      std::printf("%7.2f no schedule: %s (%s)\n", limit, cafes::to_string(r.status), r.reason.c_str());
      ++failed;
      continue;
    }
    t = std::chrono::steady_clock::now();
    const cafes::Schedule s = cafes::build_schedule(sc, r);
    const double t_build = since(t);
    t = std::chrono::steady_clock::now();
    const std::size_t bytes = cafes::schedule_to_json(s).dump(1).size();
    const double t_json = since(t);
    t = std::chrono::steady_clock::now();
    const auto violations = cafes::verify_schedule(sc, s);
    const double t_verify = since(t);
    failed += !violations.empty();
    std::printf("%7.2f %7.2f %7.2f %+6.1f%% %6lld %11s %10.2f %10.2f %6.2f%% %8.2f %7.2f %7.2f %7zu\n", limit, t_bounds,
                t_plan, 100 * (t_plan - limit) / limit, r.evaluations, cafes::to_string(r.stopped), r.makespan_s,
                r.lower_bound_s, 100 * (r.makespan_s - r.lower_bound_s) / r.makespan_s, t_build, t_json, t_verify,
                violations.size());
    if (!violations.empty())
      std::printf("        first violation: %s: %s\n", violations[0].rule.c_str(), violations[0].message.c_str());
    std::printf("        schedule document %.1f MB\n", bytes / 1e6);
    time_verify_command(text, s);
    std::fflush(stdout);
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("peak memory %.0f MB\n", ru.ru_maxrss / 1024.0);
  return failed == 0 ? 0 : 1;
}
