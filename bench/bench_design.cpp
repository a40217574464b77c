// Benchmark: design the 50 m x 12 m Venlo house (target: <= 5 s).
//   build/bench_design [GREENHOUSE.json] [repeats]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <string>
#include <vector>

#include "cafes/planner/design/design.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "bench/bench_args.hpp"

int main(int argc, char** argv) {
  std::string path = CAFES_SOURCE_DIR "/data/greenhouses/venlo-50x12.json";
  int repeats = 5;
  CLI::App app{"times `cafes design` on a greenhouse (target: median <= 5 s)"};
  app.add_option("greenhouse", path, "greenhouse JSON (default: the Venlo house)")->check(CLI::ExistingFile);
  app.add_option("repeats", repeats, "runs (default 5)")->check(CLI::Range(1, 1000));
  if (const auto rc = cafes::bench::parse_args(app, argc, argv)) return *rc;
  const cafes::Greenhouse g = cafes::load_greenhouse_file(path);
  std::vector<double> times, cpu;
  cafes::DesignResult d;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    d = cafes::design_greenhouse(g);
    cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(times.begin(), times.end());
  std::sort(cpu.begin(), cpu.end());
  int cafes = 0, supports = 0;
  for (const auto& l : d.lines) cafes += l.cafes, supports += static_cast<int>(l.supports_m.size());
  std::printf("%s (%.0f m x %.0f m): %zu lines, %d CAFEs, %d supports, cost %.0f, %s\n", g.name.c_str(), g.length_m,
              g.width_m, d.lines.size(), cafes, supports, d.cost, d.feasible ? "optimal" : "infeasible");
  std::printf("Ipopt solves %d (%s), NLopt evaluations %d\n", d.ipopt_solves, d.ipopt_status.c_str(),
              d.nlopt_evaluations);
  std::printf("design time over %d runs: min %.3f s, median %.3f s, max %.3f s (target <= 5 s): %s\n", repeats,
              times.front(), times[times.size() / 2], times.back(), times[times.size() / 2] <= 5.0 ? "PASS" : "FAIL");
  std::printf("CPU time per design: median %.3f s (wall time above includes waiting for a shared CPU)\n",
              cpu[cpu.size() / 2]);
  return times[times.size() / 2] <= 5.0 ? 0 : 1;
}
