// Signal latency of `cafes plan`: the 60-CAFE, 8,000-task scenario planned with
// --time-limit 120, SIGINT (then SIGTERM) after a few seconds of search; prints the time
// from the signal to the exit (target ≤ 1 s) and checks the schedule left at -o with the
// product's verifier.
//
//   build/bench_signal [--cafes N] [--tasks M] [--after S]
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/large_scenario.hpp"
#include "bench/bench_args.hpp"

int main(int argc, char** argv) {
  int cafes = 60, tasks = 8000;
  double after = 3.0;
  CLI::App app{"times how soon `cafes plan` ends after SIGINT on the generated large scenario"};
  app.add_option("--cafes", cafes, "CAFEs (default 60)")->check(CLI::Range(1, 10000));
  app.add_option("--tasks", tasks, "tasks (default 8000)")->check(CLI::Range(1, 100000));
  app.add_option("--after", after, "the signal after S s (default 3)")->check(cafes::cli::positive_number());
  if (const auto rc = cafes::bench::parse_args(app, argc, argv)) return *rc;
  namespace t = cafes::test;
  const std::string dir = t::temp_dir(), scen = dir + "/large.json", out = dir + "/schedule.json";
  t::write_file(scen, t::large_scenario_json(cafes, tasks).dump());
  const cafes::Scenario sc = cafes::load_scenario_file(scen);
  int bad = 0;
  for (int sig : {SIGINT, SIGTERM}) {
    double latency = 0;
    const auto r = t::run_cafes_signalled({"plan", scen, "-o", out, "--time-limit", "120", "--quiet"}, {sig}, after,
                                          &latency);
    std::string verdict = "no schedule";
    if (r.exit_code == 0 && t::file_exists(out)) {
      const auto j = nlohmann::json::parse(t::read_file(out));
      const auto vs = cafes::verify_schedule(sc, cafes::load_schedule_file(out));
      verdict = std::to_string(vs.size()) + " violation(s), stopped: " + j.value("stopped", std::string("-")) +
                ", makespan " + std::to_string(j["makespan_s"].get<double>()) + " s";
      bad += vs.empty() && j.value("stopped", "") == "signal" ? 0 : 1;
    } else {
      ++bad;
    }
    std::printf("%s after %.1f s: exit %d %.3f s after the signal; %s\n", sig == SIGINT ? "SIGINT " : "SIGTERM", after,
                r.exit_code, latency, verdict.c_str());
    std::remove(out.c_str());
  }
  return bad == 0 ? 0 : 1;
}
