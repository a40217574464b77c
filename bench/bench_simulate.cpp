// Benchmark of the dynamic model (targets: 2 CAFEs on the 1.5 m lab rig, 600 s
// schedule, >= 1,000x faster than real time; 100 CAFEs for 1 h reported).
//
//   build/bench_simulate                all cases (Dormand–Prince)
//   build/bench_simulate --quick        the 2-CAFE cases only
//   build/bench_simulate --rosenbrock   also the stiff cases by the Rosenbrock stepper
//   build/bench_simulate --line        the 100-CAFE case only
//   build/bench_simulate --line-seconds S   the 100-CAFE case over S s of schedule (default 3600)
//   build/bench_simulate --jobs N      bays integrated at once (default: one per hardware thread)
//
// Schedules are built here from clamp commands (models/kinematics.hpp): every CAFE
// shuttles out and back around its home position with seeded random dwell and travel
// times, obeying the strand speed, the switch time and the engage delay.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "cafes/models/dynamics.hpp"
#include "cafes/models/kinematics.hpp"
#include "cafes/models/rig.hpp"
#include "bench/bench_args.hpp"

using namespace cafes;

namespace {

/// Out-and-back shuttles: stationary dwell, upper for d s, dwell, lower for d s, ...
CafeMotion shuttle(const std::string& id, double home, double reach_m, const Rig& rig, double t_end, std::mt19937& rng) {
  const ClampTiming timing{rig.drive.speed_mps, rig.clamp.switch_time_s, rig.clamp.engage_delay_s};
  std::uniform_real_distribution<double> dwell(1.0, 8.0);
  std::uniform_real_distribution<double> travel(0.3, reach_m / rig.drive.speed_mps);
  std::vector<ClampCommand> cmds;
  double t = dwell(rng);
  while (true) {
    const double d = travel(rng);
    const double t_back = t + d + dwell(rng);
    if (t_back + d + 1.0 > t_end) break;
    cmds.push_back({t, ClampState::upper});
    cmds.push_back({t + d, ClampState::stationary});
    cmds.push_back({t_back, ClampState::lower});
    cmds.push_back({t_back + d, ClampState::stationary});
    t = t_back + d + dwell(rng);
  }
  return CafeMotion{id, 1.4, trajectory_from_commands(home, cmds, timing, t_end), {}};
}

struct Case {
  std::string name;
  Rig rig;
  std::vector<CafeMotion> cafes;
  DynamicsOptions options;
  double duration_s;
  double dt_s;
  double target_rtf;  // 0 = report only
};

int jobs = 0;  // --jobs

void run(const Case& c) {
  const DynamicsModel model = make_dynamics_model(c.rig, c.cafes, c.options);
  SimulationSettings s;
  s.t_end_s = c.duration_s;
  s.dt_s = c.dt_s;
  s.record_series = true;
  s.jobs = jobs;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const SimulationResult r = simulate(model, s);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rtf = c.duration_s / cpu;
  std::printf("%-52s %3zu CAFEs %5.0f s | cpu %7.3f s wall %7.3f s | %7.0fx real time (cpu) %7.0fx (wall) | %8lld steps"
              " %9lld evaluations %7lld restarts | peak transient %.2f um",
              c.name.c_str(), c.cafes.size(), c.duration_s, cpu, wall, rtf, c.duration_s / wall, r.steps,
              r.rhs_evaluations, r.restarts, r.peak_deviation_m * 1e6);
  if (c.target_rtf > 0) std::printf("  [target >= %.0fx: %s]", c.target_rtf, rtf >= c.target_rtf ? "met" : "MISSED");
  std::printf("\n");
  std::fflush(stdout);
}

Rig lab_rig() {
  return load_rig_file(std::string(CAFES_SOURCE_DIR) + "/data/rigs/epfl-1.5m.json");
}

/// A 100 m line, supports every 5 m (the paper's "distributed anchor points"), elastic
/// cables with self-weight: the greenhouse-40m cable data.
Rig long_rig() {
  Rig r = load_rig_file(std::string(CAFES_SOURCE_DIR) + "/data/rigs/greenhouse-40m.json");
  r.name = "line-100m";
  r.span_m = 100;
  r.travel_min_m = 0.2;
  r.travel_max_m = 99.8;
  r.supports_m.clear();
  for (int k = 1; k < 20; ++k) r.supports_m.push_back(5.0 * k);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, with_rosenbrock = false, line_only = false;
  double line_s = 3600;
  CLI::App app{"times the dynamic simulation against real time"};
  auto* quick_flag = app.add_flag("--quick", quick, "the lab-rig cases only");
  app.add_flag("--line", line_only, "the 100-CAFE case only")->excludes(quick_flag);
  app.add_flag("--rosenbrock", with_rosenbrock, "the stiff cases by the Rosenbrock stepper too");
  app.add_option("--line-seconds", line_s, "the 100-CAFE case over S >= 10 s of schedule (default 3600)")
      ->check(cafes::cli::number_in(10, 1e7));
  app.add_option("--jobs", jobs, "bays integrated at once (default: one per hardware thread)")->check(CLI::Range(1, 1024));
  if (const auto rc = cafes::bench::parse_args(app, argc, argv)) return *rc;
  DynamicsOptions rosenbrock;
  rosenbrock.integrator = Integrator::rosenbrock;
  std::mt19937 rng(20240601);
  const Rig lab = lab_rig();
  std::vector<CafeMotion> two{shuttle("A", 0.3, 0.35, lab, 600, rng), shuttle("B", 1.0, 0.35, lab, 600, rng)};
  if (!line_only) {  // (the lab shuttles are drawn either way: the line's come next from the same stream)
    run({"lab rig, paper model, dt 0.01 s", lab, two, {}, 600, 0.01, 1000});
    DynamicsOptions compliance;
    compliance.drive_compliance = true;
    run({"lab rig, + drive compliance", lab, two, compliance, 600, 0.01, 0});
    Rig lab_mass = lab;
    lab_mass.cables.mass_per_m_kg = 0.006;
    DynamicsOptions nodes;
    nodes.cable_nodes = 4;
    run({"lab rig, + 4 lumped cable nodes per gap", lab_mass, two, nodes, 600, 0.01, 0});
    if (with_rosenbrock) {
      DynamicsOptions nodes_rb = nodes;
      nodes_rb.integrator = Integrator::rosenbrock;
      run({"lab rig, + 4 lumped cable nodes per gap (Rosenbrock)", lab_mass, two, nodes_rb, 600, 0.01, 0});
    }
  }
  if (quick) return 0;

  const Rig line = long_rig();
  std::vector<CafeMotion> hundred;
  for (int i = 0; i < 100; ++i) {
    hundred.push_back(shuttle("C" + std::to_string(i), 0.613 + i * 0.99, 0.3, line, line_s, rng));
  }
  run({"100 m line, 19 supports, elastic, dt 0.1 s", line, hundred, {}, line_s, 0.1, 0});
  if (with_rosenbrock) run({"100 m line, 19 supports, elastic, dt 0.1 s (Rosenbrock)", line, hundred, rosenbrock, line_s, 0.1, 0});
  return 0;
}
