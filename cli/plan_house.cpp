// `cafes plan-house HOUSE_TASKS`: every line of a designed greenhouse planned for a day's
// tasks, in parallel.
//
//   cafes plan-house HOUSE_TASKS [-o OUT] [--jobs N] [--svg FILE] [--time-limit S]
//                          [--effort E] [--quiet]
//
// The house schedule (`cafes.house-schedule/1`) goes to stdout or -o FILE, the summary
// table to stderr. Exit 0 when every task is planned, 1 when some are unassigned or a line
// has no verified schedule (the rest is still written), 2 on bad input.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cafes/core/cancel.hpp"
#include "cafes/core/output.hpp"
#include "cafes/core/parallel.hpp"
#include "cafes/planner/house/house_report.hpp"
#include "cafes/planner/house/house_tasks.hpp"
#include "cafes/planner/house/limits.hpp"
#include "cafes/planner/house/plan_house.hpp"

namespace cafes::cli {

namespace {

struct PlanHouseOptions {
  std::string house_tasks;
  std::string output = "-";
  std::string svg;
  int jobs = 0;
  std::optional<double> time_limit_s;
  std::optional<double> effort;
  bool quiet = false;
};

void print_summary(const HouseTasks& h, const HousePlan& p, int jobs, double wall_s) {
  int cafes = 0;
  for (const HouseLine& l : p.lines) cafes += l.cafes;
  std::fprintf(stderr, "plan-house %s: %zu tasks on %zu lines of %s (%d CAFEs), %d job(s)\n", h.name.c_str(),
               h.tasks.size(), p.lines.size(), h.greenhouse.name.c_str(), cafes, jobs);
  std::fprintf(stderr, "  line     y m  CAFEs  tasks     work s  makespan s    bound s  busy %%  status      plan s\n");
  for (const HouseLine& l : p.lines) {
    const bool ok = l.result.verified();
    char makespan[32] = "-", busy[16] = "-";
    if (ok) {
      std::snprintf(makespan, sizeof makespan, "%.1f", l.result.schedule->makespan_s);
      std::snprintf(busy, sizeof busy, "%.1f", 100 * l.utilisation());
    }
    std::fprintf(stderr, "  %4zu %7.2f %6d %6zu %10.1f %11s %10.1f %7s  %-10s %7.2f\n", l.index, l.y_m, l.cafes,
                 l.tasks.size(), l.work_s, makespan, l.result.plan.lower_bound_s, busy, l.status().c_str(),
                 l.elapsed_s);
    if (!ok && !l.result.plan.reason.empty()) std::fprintf(stderr, "        %s\n", l.result.plan.reason.c_str());
  }
  const std::size_t unassigned = p.assignment.unassigned.size();
  std::fprintf(stderr, "  house makespan %.1f s; %zu task(s) unassigned; planned in %.2f s wall\n", p.makespan_s,
               unassigned, wall_s);
  for (std::size_t k = 0; k < unassigned && k < 5; ++k) {
    const Unassigned& u = p.assignment.unassigned[k];
    std::fprintf(stderr, "  unassigned %s: %s\n", h.tasks[u.task].id.c_str(), u.reason.c_str());
  }
  if (unassigned > 5) std::fprintf(stderr, "  ... and %zu more (see \"unassigned\")\n", unassigned - 5);
}

int run_plan_house(const PlanHouseOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const OutputFiles out({{"-o", o.output}, {"--svg", o.svg}});
  const HouseTasks h = load_house_tasks_file(o.house_tasks);
  HousePlanOptions po;
  po.jobs = resolve_jobs(o.jobs);
  po.time_limit_s = o.time_limit_s;
  po.effort = o.effort;
  po.terminate = [] { return interrupted(); };
  const HousePlan p = plan_house(h, po);
  out.write({json_text(house_schedule_to_json(h, p), 1), o.svg.empty() ? std::string() : house_svg(h, p)});
  if (!o.quiet) {
    print_summary(h, p, po.jobs, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return p.complete() ? 0 : 1;
}

}  // namespace

void setup_plan_house(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<PlanHouseOptions>();
  auto* sub = app.add_subcommand("plan-house", "plan every line of a designed greenhouse for a day's tasks");
  sub->add_option("HOUSE_TASKS", o->house_tasks, "house task list (cafes.house-tasks/1), - for stdin")->required();
  sub->add_option("-o,--output", o->output, "house schedule (cafes.house-schedule/1) to FILE (default: stdout)");
  sub->add_option("--svg", o->svg, "also draw the plan view to FILE");
  sub->add_option("--jobs", o->jobs, "lines planned at once (default: one per hardware thread)")
      ->check(CLI::Range(1, static_cast<int>(house_limits::max_jobs)));
  sub->add_option_function<double>(
         "--time-limit", [o](double s) { o->time_limit_s = s; },
         "the planner's safety stop per line in s (default: the task list's options.time_limit_s, else 10)")
      ->check(CLI::Range(1e-3, house_limits::max_time_limit_s));
  sub->add_option_function<double>(
         "--effort", [o](double e) { o->effort = e; },
         "the planner's deterministic work limit per line, about E s of evaluations (default: the task list's "
         "options.effort, else 1; 0: none, each line searches until the time limit)")
      ->check(CLI::Range(0.0, house_limits::max_effort));
  sub->add_flag("--quiet", o->quiet, "no summary on stderr");
  sub->callback([o, &ctx] { ctx.exit_code = run_plan_house(*o); });
}

}  // namespace cafes::cli
