// `cafes verify SCENARIO SCHEDULE`: checks any schedule (ours or hand-made) against its
// scenario with the independent verifier. Violations are listed on stderr (one line
// each: time, rule, CAFE, task, what is wrong); `-o FILE` (or `-o -`) also writes them
// as JSON (`cafes.verification/1`). Exit 0 when valid, 1 with violations, 2 bad input.
#include <cstdio>
#include <future>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cafes/core/output.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"

namespace cafes::cli {

namespace {

struct VerifyOptions {
  std::string scenario;
  std::string schedule;
  std::string output;
  bool quiet = false;
};

int run_verify(const VerifyOptions& o) {
  const OutputFiles out({{"-o", o.output}});
  // The two documents are read at once, the schedule on a thread of its own (unless both
  // come from stdin); a problem in the scenario is the one reported, as when read in turn.
  std::future<Schedule> schedule;
  if (!(o.scenario == "-" && o.schedule == "-")) {
    schedule = std::async(std::launch::async, [&o] { return load_schedule_file(o.schedule); });
  }
  const Scenario sc = load_scenario_file(o.scenario);
  const Schedule s = schedule.valid() ? schedule.get() : load_schedule_file(o.schedule);
  const std::vector<Violation> vs = verify_schedule(sc, s);
  if (!o.output.empty()) {
    out.write({json_text(verification_to_json(sc, vs), 1)});
  }
  if (!o.quiet) {
    for (const Violation& v : vs) {
      char t[32];
      std::snprintf(t, sizeof t, "%10.3f s", v.t_s);
      std::cerr << t << "  " << v.rule;
      if (!v.cafe.empty()) std::cerr << "  CAFE " << v.cafe;
      if (!v.task.empty()) std::cerr << "  task " << v.task;
      std::cerr << ": " << v.message << "\n";
    }
    if (vs.empty()) {
      std::cerr << "valid: " << s.cafes.size() << " CAFEs, " << sc.tasks.size() << " tasks, makespan "
                << s.makespan_s << " s; every rule holds\n";
    } else {
      std::cerr << vs.size() << " violation(s)\n";
    }
  }
  return vs.empty() ? 0 : 1;
}

}  // namespace

void setup_verify(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<VerifyOptions>();
  auto* sub = app.add_subcommand("verify", "check a schedule against its scenario (every rule, independently)");
  sub->add_option("SCENARIO", opts->scenario, "scenario JSON (cafes.scenario/1), - for stdin")->required();
  sub->add_option("SCHEDULE", opts->schedule, "schedule JSON (cafes.schedule/1), - for stdin")->required();
  sub->add_option("-o,--output", opts->output, "also write the violations as JSON to FILE (- for stdout)");
  sub->add_flag("--quiet", opts->quiet, "print nothing; the exit code tells");
  sub->callback([opts, &ctx] { ctx.exit_code = run_verify(*opts); });
}

}  // namespace cafes::cli
