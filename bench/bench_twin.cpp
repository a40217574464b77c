// Benchmark of the digital twin's dynamics (target: 12 CAFEs at >= 20x real time with
// transients on): the 40 m greenhouse line scenario (12 CAFEs, 300 tasks, supports every
// 8 m) is planned, and its clamp commands are fed to control::Twin as `cafes twin` does
// (each command sent 1 s before its cam starts), stepped at the 50 Hz telemetry rate with
// the true state and the telemetry of every CAFE read at every tick; no transport, so the
// figure is the twin's own computing speed.
//
//   build/bench_twin [--duration S]   (default: the whole schedule)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "cafes/control/twin.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "bench/bench_args.hpp"

using namespace cafes;

int main(int argc, char** argv) {
  double duration = 0;
  CLI::App app{"times the digital twin against real time"};
  app.add_option("--duration", duration, "simulated time, s (default: the whole schedule)")->check(cafes::cli::positive_number());
  if (const auto rc = cafes::bench::parse_args(app, argc, argv)) return *rc;
  const Scenario sc = load_scenario_file(std::string(CAFES_SOURCE_DIR) + "/data/scenarios/greenhouse-40m.json");
  PlanOptions po;
  po.time_limit_s = 2;
  const PlanResult plan = cafes::plan(sc, po);
  if (plan.status != PlanStatus::optimal && plan.status != PlanStatus::feasible) {
    std::printf("no schedule: %s\n", to_string(plan.status));
    return 1;
  }
  struct Sent {
    double send_s;
    control::ClampMessage message;
  };
  std::vector<Sent> commands;
  const double delay = sc.rig.clamp.engage_delay_s;
  for (std::size_t i = 0; i < plan.commands.size(); ++i) {
    int k = 0;
    for (const ClampCommand& c : plan.commands[i]) {
      const double effect = c.t_s + delay + 1.0;  // schedule time 0 at rig time 1 s
      commands.push_back({effect - delay - 1.0, {sc.cafes[i].id + "-" + std::to_string(k++), sc.cafes[i].id, c.clamp, effect}});
    }
  }
  std::sort(commands.begin(), commands.end(), [](const Sent& a, const Sent& b) { return a.send_s < b.send_s; });
  const double t_end = duration > 0 ? duration : plan.makespan_s + 2;
  for (const bool transients : {true, false}) {
    control::TwinOptions o;
    o.transients = transients;
    control::Twin twin(sc, o);
    std::size_t next = 0;
    long long faults = 0;
    const auto w0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    double sink = 0;
    const double dt = 1.0 / twin.telemetry_rate_hz();
    for (long long k = 1; static_cast<double>(k) * dt <= t_end; ++k) {
      const double t = static_cast<double>(k) * dt;
      while (next < commands.size() && commands[next].send_s <= t) {
        faults += static_cast<long long>(twin.command(commands[next++].message, twin.time()).size());
      }
      faults += static_cast<long long>(twin.advance(t).size());
      for (const control::Telemetry& m : twin.truth()) sink += m.z_m;
      for (const control::Telemetry& m : twin.telemetry()) sink += m.z_m;
    }
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    std::printf("twin %-18s %zu CAFEs, %zu commands, %.0f s of schedule | cpu %.2f s (%.0fx real time) wall %.2f s (%.0fx)"
                " | %lld faults%s\n",
                transients ? "(transients on)" : "(static sag)", sc.cafes.size(), next, t_end, cpu, t_end / cpu, wall,
                t_end / wall, faults, transients ? (t_end / cpu >= 20 ? "  [target >= 20x: met]" : "  [target >= 20x: MISSED]") : "");
    if (sink == 12345.678) std::printf(" ");
  }
  return 0;
}
