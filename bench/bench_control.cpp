// Open vs closed loop under the same faults (README, "Running the rig"): the twin
// (control/twin.hpp) with a drive 3 % fast and 2 mm knot jumps every 0.25 m of drive
// cable, the executive (control/executive.hpp) over TCP on 127.0.0.1, scored from the
// twin's true positions (control/evaluation.hpp).
//
//   build/bench_control              the lab rig (mixed-mode-lab) and the 40 m line (greenhouse-40m)
//   build/bench_control --quick      the lab rig only
//   build/bench_control --real-time  the twin's clock in real time (time scale 10 on the lab
//                                    rig, 20 on the 40 m line) instead of lock-step
//
// Each run plans the scenario (plan(), effort 2, seed 1: the same schedule on any machine),
// starts the twin in a thread and plays the schedule. By default the twin runs lock-step
// (it advances only after the executive has answered each tick), so the figures do not
// depend on the machine's load; re-plans then stop at their work limit (0.2). A third run
// on each rig loses one CAFE half-way through the schedule (closed loop only); the last two
// add clamps that take effect 0.25 s later than the rig's engage delay. The re-plan
// column is the largest wall time of one re-plan (plan, schedule, verify), ms. Last, the
// largest re-plan the executive makes, timed alone: all 300 tasks of the 40 m line from its
// start state, warm-started from its schedule, with the real-time budget (0.2 s).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cafes/control/evaluation.hpp"
#include "cafes/control/executive.hpp"
#include "cafes/control/transport.hpp"
#include "cafes/control/twin.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "bench/bench_args.hpp"

using namespace cafes;
using namespace cafes::control;

namespace {

/// How much later than the rig's engage delay the clamps take effect in the last two runs, s.
constexpr double kLateClamps_s = 0.25;

struct Case {
  std::string rig, scenario;
  double time_scale;
  std::string lose;  // the CAFE lost half-way in the third run
};

struct Outcome {
  RunEvaluation eval;
  ExecutiveReport report;
  double wall_s = 0;
  double replan_wall_s = 0;  ///< the longest re-plan, wall s
};

Outcome run(const Scenario& sc, const Schedule& sch, const TwinOptions& twin_options, bool open_loop, const TwinClock& clock) {
  std::promise<int> port;
  std::vector<nlohmann::json> twin_log, exec_log;
  std::thread twin_thread([&] {
    Twin twin(sc, twin_options);
    auto tr = tcp_accept({"127.0.0.1", 0}, [&](int p) { port.set_value(p); }, 60);
    run_twin(twin, *tr, clock, 1e6, [&](const Telemetry& t) {
      twin_log.push_back({{"t_s", t.t_s}, {"cafe", t.cafe}, {"x_m", t.x_m}, {"z_m", t.z_m}, {"clamp", to_string(t.clamp)}});
    });
  });
  const auto wall0 = std::chrono::steady_clock::now();
  Outcome out;
  {
    auto tr = tcp_connect({"127.0.0.1", port.get_future().get()}, 10);
    ExecutiveOptions eo;
    eo.open_loop = open_loop;
    out.report = run_executive(sc, sch, *tr, eo, [&](const nlohmann::json& line) { exec_log.push_back(line); });
  }
  twin_thread.join();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  out.eval = evaluate_run(sc, twin_log, exec_log);
  for (const nlohmann::json& line : exec_log) {
    if (line.at("type") == "replan") out.replan_wall_s = std::max(out.replan_wall_s, line.at("plan_time_s").get<double>());
  }
  return out;
}

void row(const Case& c, const Scenario& sc, const std::string& mode, const Outcome& o, double makespan_s) {
  const bool crews = std::any_of(sc.tasks.begin(), sc.tasks.end(), [](const TaskSpec& t) { return t.crew > 1; });
  char pair[32] = "no crews";
  if (crews) std::snprintf(pair, sizeof pair, "%.1f", 1e3 * o.eval.worst_pair_error_m);
  char replan[32] = "-";
  if (o.eval.replans > 0) std::snprintf(replan, sizeof replan, "%.0f", 1e3 * o.replan_wall_s);
  // the schedule's time 0 is rig time lead_s
  const double run_s = o.report.duration_s - ExecutiveOptions{}.lead_s;
  std::printf("| %s | %s | %.1f | %.1f | %s | %d / %d | %d | %s | %.1f | %.0f / %.0f | %.0f |\n", c.rig.c_str(), mode.c_str(),
              1e3 * o.eval.final_task_error_m, 1e3 * o.eval.worst_task_error_m, pair, o.eval.tasks_done, o.eval.tasks,
              o.eval.replans, replan, 1e3 * o.eval.min_clearance_m, run_s, makespan_s, o.wall_s);
  std::fflush(stdout);
}

/// The re-plan the executive makes at its largest: every task of the 40 m line (12 CAFEs ×
/// 300 tasks) from its start state, warm-started from its schedule, with the executive's
/// real-time budget (0.2 s: the planner gets 80 %, then the schedule and its verification).
void replan_timing(const Scenario& sc, const Schedule& sch, int repeats) {
  std::vector<double> wall_ms;
  int violations = 0;
  double worst_makespan = 0;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    PlanOptions po;
    po.time_limit_s = 0.8 * 0.2;
    po.stagger_s = sc.options.stagger_s;
    po.warm_start = warm_start_from(sch);
    const PlanResult r = plan(sc, po);
    const Schedule again = build_schedule(sc, r);
    violations += static_cast<int>(verify_schedule(sc, again).size());
    wall_ms.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    worst_makespan = std::max(worst_makespan, r.makespan_s);
  }
  std::sort(wall_ms.begin(), wall_ms.end());
  std::printf("\nre-plan of all %zu tasks, %zu CAFEs, warm start, budget 200 ms (%d runs): median %.0f ms, max %.0f ms; "
              "makespan at most %.2f s (schedule %.2f s); %d violations\n",
              sc.tasks.size(), sc.cafes.size(), repeats, wall_ms[wall_ms.size() / 2], wall_ms.back(), worst_makespan,
              sch.makespan_s, violations);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, real_time = false;
  CLI::App app{"open vs closed loop under the same faults"};
  app.add_flag("--quick", quick, "the lab rig only");
  app.add_flag("--real-time", real_time, "the twin's clock in real time (10x on the lab rig, 20x on the 40 m line), not lock-step");
  if (const auto rc = cafes::bench::parse_args(app, argc, argv)) return *rc;
  std::vector<Case> cases{{"lab rig, 1.5 m, 3 CAFEs", "data/scenarios/mixed-mode-lab.json", 10, "C"}};
  if (!quick) cases.push_back({"40 m line, 12 CAFEs, 300 tasks", "data/scenarios/greenhouse-40m.json", 20, "G06"});
  TwinOptions faults;
  faults.faults.speed_error = 0.03;
  faults.faults.knot_every_m = 0.25;
  faults.faults.knot_jump_m = 0.002;
  std::printf("| rig | executive | final task error, mm | worst task error, mm | worst pair error, mm | tasks done | re-plans | longest re-plan, ms | smallest clearance, mm | run / planned, s | wall, s |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Case& c : cases) {
    const Scenario sc = load_scenario_file(std::string(CAFES_SOURCE_DIR) + "/" + c.scenario);
    PlanOptions po;
    po.time_limit_s = 60;
    po.effort = 2.0;
    po.stagger_s = sc.options.stagger_s;
    const PlanResult p = plan(sc, po);
    const Schedule sch = build_schedule(sc, p);
    const TwinClock clock{!real_time, c.time_scale, 300};
    row(c, sc, "open loop", run(sc, sch, faults, true, clock), p.makespan_s);
    row(c, sc, "closed loop", run(sc, sch, faults, false, clock), p.makespan_s);
    TwinOptions lost = faults;
    lost.faults.losses = {{c.lose, 0.5 * p.makespan_s}};
    row(c, sc, "closed loop, " + c.lose + " lost at " + std::to_string(static_cast<int>(0.5 * p.makespan_s)) + " s",
        run(sc, sch, lost, false, clock), p.makespan_s);
    // clamps that take effect 0.25 s later than the rig's engage delay says (the closed loop
    // measures the lag from its first stops)
    TwinOptions late = faults;
    late.faults.engage_delay_s = sc.rig.clamp.engage_delay_s + kLateClamps_s;
    row(c, sc, "open loop, clamps 0.25 s late", run(sc, sch, late, true, clock), p.makespan_s);
    row(c, sc, "closed loop, clamps 0.25 s late", run(sc, sch, late, false, clock), p.makespan_s);
    if (sc.tasks.size() >= 300) replan_timing(sc, sch, 10);
  }
  return 0;
}
