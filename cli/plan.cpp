// `cafes plan SCENARIO`: clamp timetables for every CAFE of a scenario.
//
//   cafes plan SCENARIO [-o SCHEDULE.json] [--svg FILE] [--time-limit S] [--seed N]
//                       [--stagger S] [--effort E] [--threads N] [--start-time ISO8601] [--quiet]
//
// The schedule JSON (`cafes.schedule/2`) goes to stdout or -o FILE; the summary to
// stderr. The planner's output is checked by the independent verifier before anything
// is written: a schedule that fails is refused (exit 1, violations listed). Infeasible
// problems and searches that find nothing exit 1 with the reason; bad input exits 2.
// The time limit covers the whole command (loading, search, verification, writing).
// SIGINT / SIGTERM stop the search: the best schedule so far is verified and written
// with "stopped": "signal" (exit 0); a second signal ends the process at once.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/commands.hpp"
#include "cli/options.hpp"
#include "cafes/core/cancel.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/limits.hpp"
#include "cafes/core/output.hpp"
#include "cafes/core/utc_time.hpp"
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
  double effort = 0;
  int threads = 0;  ///< 0: one per hardware thread
  std::string start_time;  ///< ISO 8601 UTC time of t = 0, "" = none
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
  e << "  search: " << fmt("%.2f", r.elapsed_s) << " s, " << r.evaluations << " evaluations, stopped: "
    << to_string(r.stopped);
  if (r.searches > 1) {
    e << " (" << r.searches << " searches side by side; the schedule is "
      << (r.best_search == 0 ? std::string("the first's") : "search " + std::to_string(r.best_search + 1) + "'s") << ")";
  }
  e << "\n";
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

/// Work limits of `cafes plan` (docs/limits.md), checked once the scenario is read.
inline constexpr WorkLimit kPlanMaxTasks{"plan.tasks", 100000, "tasks"};
inline constexpr WorkLimit kPlanMaxCafes{"plan.cafes", 1000, "CAFEs"};

/// Time to keep free after the search for building, verifying and writing the schedule of
/// `sc`, s. Measured on a busy 2-core machine (bench_large, 12 × 2,000 to 160 × 64,000): the
/// document and its writing about 30 µs per task, building and verifying it — the sag of every
/// event over all CAFEs — about 1 µs per task and CAFE; the SVG half as much again.
double post_search_s(const Scenario& sc, bool svg) {
  const double tasks = static_cast<double>(sc.tasks.size()), cafes = static_cast<double>(sc.cafes.size());
  return (svg ? 1.5 : 1.0) * (3e-5 * (tasks + cafes) + 1e-6 * tasks * cafes);
}

int run_plan(const PlanCliOptions& o) {
  // a signal stops the search; the best schedule found is still written
  const OutputFiles out({{"-o", o.output}, {"--svg", o.svg}}, OnSignal::finish);
  const auto t0 = std::chrono::steady_clock::now();
  if (!o.start_time.empty()) {
    std::string why;
    if (!UtcTime::parse(o.start_time, &why)) throw InputError("--start-time", why);
  }
  Scenario sc = load_scenario_file(o.scenario);
  kPlanMaxTasks.check(static_cast<double>(sc.tasks.size()), sc.source + ": $.tasks");
  kPlanMaxCafes.check(static_cast<double>(sc.cafes.size()), sc.source + ": $.cafes");
  if (o.stagger_s) sc.options.stagger_s = *o.stagger_s;
  PlanOptions po;
  const double limit_s = o.time_limit_s.value_or(sc.options.time_limit_s);
  const double loaded_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // the search gets what loading and the work after it leave of the limit (at least a
  // tenth of it: a schedule is always searched for)
  po.time_limit_s = std::max(0.1 * limit_s, limit_s - loaded_s - post_search_s(sc, !o.svg.empty()));
  po.seed = o.seed.value_or(sc.options.seed);
  po.stagger_s = sc.options.stagger_s;
  po.effort = o.effort;
  po.threads = o.threads > 0 ? o.threads : hardware_plan_threads();
  po.terminate = [] { return interrupted(); };
  const bool live = !o.quiet && ::isatty(STDERR_FILENO);
  if (live) {
    po.on_progress = [loaded_s, limit_s](const PlanProgress& p) {
      std::string best = std::isfinite(p.best_makespan_s) ? fmt("%.2f s", p.best_makespan_s) : std::string("-");
      std::string gap = std::isfinite(p.best_makespan_s) && p.best_makespan_s > 0
                            ? fmt("%.2f %%", 100.0 * (p.best_makespan_s - p.lower_bound_s) / p.best_makespan_s)
                            : std::string("-");
      std::cerr << "\r  " << fmt("%.1f", loaded_s + p.elapsed_s) << " / " << fmt("%.1f s", limit_s) << "  best "
                << best << "  bound " << fmt("%.2f s", p.lower_bound_s) << "  gap " << gap << "  ("
                << p.evaluations << " evaluations)    " << std::flush;
    };
  }
  const PlanResult r = plan(sc, po);
  if (live) std::cerr << "\n";
  const bool by_signal = r.stopped == StopReason::cancelled;
  if (by_signal && r.status != PlanStatus::optimal && r.status != PlanStatus::feasible) {
    std::cerr << "interrupted: no schedule found yet, nothing written\n";
    return 130;
  }
  if (r.status == PlanStatus::infeasible) {
    std::cerr << "infeasible: " << r.reason << "\n";
    return 1;
  }
  if (r.status == PlanStatus::timeout) {
    std::cerr << "no schedule: " << (r.reason.empty() ? "none found" : r.reason) << " (time limit "
              << po.time_limit_s << " s)\n";
    return 1;
  }
  Schedule s = build_schedule(sc, r);
  if (by_signal) s.stopped = "signal";
  s.start_time = o.start_time;
  // the verifier and the writing of the documents run side by side (2 cores: this is most of
  // the time from a signal to the exit); nothing is written unless the schedule passes
  auto verified = std::async(std::launch::async, [&] { return verify_schedule(sc, s); });
  const std::vector<std::string> texts = {json_text(schedule_to_json(s), 1),
                                          o.svg.empty() ? std::string() : space_time_svg(sc, s)};
  const std::vector<Violation> vs = verified.get();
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
  out.write(texts);
  if (!o.quiet) print_summary(sc, r, s);
  if (by_signal && !o.quiet) std::cerr << "  stopped by a signal: the best schedule found so far\n";
  return 0;
}

}  // namespace

void setup_plan(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<PlanCliOptions>();
  auto* sub = app.add_subcommand("plan", "clamp on/off timetables for every CAFE of a scenario");
  sub->add_option("SCENARIO", o->scenario, "scenario JSON (cafes.scenario/1), - for stdin")->required();
  sub->add_option("-o,--output", o->output, "schedule JSON (cafes.schedule/2) to FILE (default: stdout)");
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
  sub->add_option("--effort", o->effort,
                  "deterministic work limit, about E s of evaluations per search: the same input, seed and --threads "
                  "give the same schedule on any machine (default 0: search until the time limit)")
      ->check(number_in(0.0, 1.0e6));
  sub->add_option("--threads", o->threads,
                  "searches side by side, one per thread, each with its own random stream; the best schedule wins "
                  "(default: one per hardware thread)")
      ->check(CLI::Range(1, kMaxPlanThreads));
  sub->add_option("--start-time", o->start_time,
                  "absolute UTC time of t = 0, ISO 8601: YYYY-MM-DDTHH:MM:SS[.ffffff]Z (written as start_time)");
  sub->add_flag("--quiet", o->quiet, "no summary or progress on stderr");
  sub->callback([o, &ctx] { ctx.exit_code = run_plan(*o); });
}

}  // namespace cafes::cli
