// `cafes plan SCENARIO`: clamp timetables for every CAFE of a scenario.
//
//   cafes plan SCENARIO [-o SCHEDULE.json] [--svg FILE] [--time-limit S] [--seed N]
//                       [--stagger S] [--quiet]
//
// The schedule JSON (`cafes.schedule/1`) goes to stdout or -o FILE; the summary to
// stderr. The planner's output is checked by the independent verifier before anything
// is written: a schedule that fails is refused (exit 1, violations listed). Infeasible
// problems and searches that find nothing exit 1 with the reason; bad input exits 2.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "cafes/core/output.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/space_time_svg.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "cafes/core/format.hpp"

namespace cafes::cli {

namespace {

struct PlanCliOptions {
  std::string scenario;
  std::string output = "-";
  std::string svg;
  std::optional<double> time_limit_s;
  std::optional<std::uint64_t> seed;
  std::optional<double> stagger_s;
  bool quiet = false;
};

/// Total length of the union of intervals, s.
double union_length(std::vector<std::pair<double, double>> iv) {
  std::sort(iv.begin(), iv.end());
  double total = 0, a = -std::numeric_limits<double>::infinity(), b = a;
  for (const auto& [x, y] : iv) {
    if (y <= x) continue;
    if (x > b) {
      if (b > a) total += b - a;
      a = x, b = y;
    } else {
      b = std::max(b, y);
    }
  }
  if (b > a) total += b - a;
  return total;
}

void print_summary(const Scenario& sc, const PlanResult& r, const Schedule& s) {
  std::ostream& e = std::cerr;
  const double gap = s.makespan_s > 0 ? 100.0 * (s.makespan_s - s.lower_bound_s) / s.makespan_s : 0.0;
  e << "plan " << (sc.name.empty() ? sc.source : sc.name) << ": " << sc.cafes.size() << " CAFEs, " << sc.tasks.size()
    << " tasks on " << (sc.rig.name.empty() ? "the rig" : sc.rig.name) << " (" << fmt("%.3g", sc.rig.span_m)
    << " m, " << fmt("%.0f", sc.rig.drive.speed_mps * 1000) << " mm/s)\n";
  e << "  makespan " << fmt("%.2f", s.makespan_s) << " s, lower bound " << fmt("%.2f", s.lower_bound_s)
    << " s, gap " << fmt("%.2f", gap) << " %  (" << s.status << ")\n";
  e << "  search: " << fmt("%.2f", r.elapsed_s) << " s, " << r.evaluations << " evaluations\n";
  e << "  CAFE          tasks   busy s   moving s   idle s   switches\n";
  for (std::size_t c = 0; c < s.cafes.size(); ++c) {
    const CafeSchedule& cs = s.cafes[c];
    std::vector<std::pair<double, double>> busy, moving, either;
    int tasks = 0;
    for (const ScheduledTask& t : cs.tasks) {
      busy.emplace_back(t.start_s, t.end_s);
      if (t.phase != "place") ++tasks;
    }
    for (std::size_t k = 1; k < cs.trajectory.size(); ++k) {
      const Knot& a = cs.trajectory[k - 1];
      const Knot& b = cs.trajectory[k];
      if (a.position_m != b.position_m) moving.emplace_back(a.t_s, std::min(b.t_s, s.makespan_s));
    }
    either = busy;
    either.insert(either.end(), moving.begin(), moving.end());
    const double idle = std::max(0.0, s.makespan_s - union_length(either));
    char line[160];
    std::snprintf(line, sizeof line, "  %-12s %6d %8.1f %10.1f %8.1f %10zu\n", cs.id.c_str(), tasks,
                  union_length(busy), union_length(moving), idle, cs.commands.size());
    e << line;
  }
}

int run_plan(const PlanCliOptions& o) {
  const OutputFiles out({{"-o", o.output}, {"--svg", o.svg}});
  Scenario sc = load_scenario_file(o.scenario);
  if (o.stagger_s) sc.options.stagger_s = *o.stagger_s;
  PlanOptions po;
  po.time_limit_s = o.time_limit_s.value_or(sc.options.time_limit_s);
  po.seed = o.seed.value_or(sc.options.seed);
  po.stagger_s = sc.options.stagger_s;
  const bool live = !o.quiet && ::isatty(STDERR_FILENO);
  if (live) {
    po.on_progress = [](const PlanProgress& p) {
      std::string best = std::isfinite(p.best_makespan_s) ? fmt("%.2f s", p.best_makespan_s) : std::string("-");
      std::string gap = std::isfinite(p.best_makespan_s) && p.best_makespan_s > 0
                            ? fmt("%.2f %%", 100.0 * (p.best_makespan_s - p.lower_bound_s) / p.best_makespan_s)
                            : std::string("-");
      std::cerr << "\r  " << fmt("%6.2f s", p.elapsed_s) << "  best " << best << "  bound "
                << fmt("%.2f s", p.lower_bound_s) << "  gap " << gap << "      " << std::flush;
    };
  }
  const PlanResult r = plan(sc, po);
  if (live) std::cerr << "\n";
  if (r.status == PlanStatus::infeasible) {
    std::cerr << "infeasible: " << r.reason << "\n";
    return 1;
  }
  if (r.status == PlanStatus::timeout) {
    std::cerr << "no schedule: " << (r.reason.empty() ? "none found" : r.reason) << " (time limit "
              << po.time_limit_s << " s)\n";
    return 1;
  }
  const Schedule s = build_schedule(sc, r);
  const std::vector<Violation> vs = verify_schedule(sc, s);
  if (!vs.empty()) {
    std::cerr << "refusing to emit the schedule: it fails verification (" << vs.size() << " violation(s))\n";
    for (const Violation& v : vs) {
      std::cerr << "  " << fmt("%.3f s", v.t_s) << "  " << v.rule;
      if (!v.cafe.empty()) std::cerr << "  CAFE " << v.cafe;
      if (!v.task.empty()) std::cerr << "  task " << v.task;
      std::cerr << ": " << v.message << "\n";
    }
    return 1;
  }
  out.write({json_text(schedule_to_json(s), 1), o.svg.empty() ? std::string() : space_time_svg(sc, s)});
  if (!o.quiet) print_summary(sc, r, s);
  return 0;
}

}  // namespace

void setup_plan(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<PlanCliOptions>();
  auto* sub = app.add_subcommand("plan", "clamp on/off timetables for every CAFE of a scenario");
  sub->add_option("SCENARIO", o->scenario, "scenario JSON (cafes.scenario/1), - for stdin")->required();
  sub->add_option("-o,--output", o->output, "schedule JSON (cafes.schedule/1) to FILE (default: stdout)");
  sub->add_option("--svg", o->svg, "also draw the space-time diagram to FILE");
  sub->add_option_function<double>(
         "--time-limit", [o](double s) { o->time_limit_s = s; },
         "search time limit in s (default: the scenario's options.time_limit_s, else 2)")
      ->check(positive_number());
  sub->add_option_function<std::uint64_t>(
      "--seed", [o](std::uint64_t n) { o->seed = n; }, "random seed (default: the scenario's options.seed, else 1)");
  sub->add_option_function<double>(
         "--stagger", [o](double s) { o->stagger_s = s; },
         "min time in s between clamp-ons of different CAFEs (simultaneous group switches excepted)")
      ->check(non_negative_number());
  sub->add_flag("--quiet", o->quiet, "no summary or progress on stderr");
  sub->callback([o, &ctx] { ctx.exit_code = run_plan(*o); });
}

}  // namespace cafes::cli
