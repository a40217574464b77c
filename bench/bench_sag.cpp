// Benchmark: one elastic static solve with 1,000 CAFEs on a 200 m line with a support
// every 5 m (data/rigs/line-200m.json), repeated; prints the median time per solve and
// the agreement with the taut-string closed form.
//
//   build/bench_sag [RIG] [SOLVES]      (defaults: data/rigs/line-200m.json, 500)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cafes/models/rig.hpp"
#include "cafes/models/sag.hpp"
#include "bench/bench_args.hpp"

namespace {

/// Largest relative deviation of the node sags from the closed form M/H, with H either
/// the pretension (H_span ≤ 0) or each span's horizontal tension found by the solver.
double closed_form_deviation(const cafes::Rig& rig, const std::vector<cafes::PointLoad>& loads,
                             const cafes::SagResult& r, bool use_solved_tension) {
  double worst = 0;
  for (std::size_t k = 0; k < loads.size(); ++k) {
    const double x = loads[k].position_m;
    // The node of this load and its right segment give the span's horizontal tension.
    const auto it = std::lower_bound(r.node_position_m.begin(), r.node_position_m.end(), x - 1e-9);
    const std::size_t i = static_cast<std::size_t>(it - r.node_position_m.begin());
    if (r.node_sag_m[i] == 0) continue;  // on a support
    double H = rig.cables.count * rig.cables.pretension_N;
    if (use_solved_tension) {
      const double dx = r.node_position_m[i + 1] - r.node_position_m[i];
      const double dz = r.node_sag_m[i + 1] - r.node_sag_m[i];
      H = r.segment_tension_total_N[i] * dx / std::hypot(dx, dz);
    }
    const double oracle = cafes::taut_string_sag(rig, loads, x, H);
    worst = std::max(worst, std::abs(r.sag_m[k] - oracle) / oracle);
  }
  return worst;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = std::string(CAFES_SOURCE_DIR) + "/data/rigs/line-200m.json";
  int solves = 500;
  CLI::App app{"times the elastic sag model with 1,000 CAFEs on a rig"};
  app.add_option("rig", path, "rig JSON (default: data/rigs/line-200m.json)")->check(CLI::ExistingFile);
  app.add_option("solves", solves, "solves (default 500)")->check(CLI::Range(1, 1000000));
  if (const auto rc = cafes::bench::parse_args(app, argc, argv)) return *rc;
  cafes::Rig rig = cafes::load_rig_file(path);
  rig.sag_model = cafes::SagModel::elastic;
  const int n = 1000;
  std::vector<cafes::PointLoad> loads;
  for (int i = 1; i <= n; ++i) loads.push_back({rig.span_m * i / (n + 1), 1.4});

  std::printf("rig %s: span %g m, %zu supports, %d cables at %g N, EA %g N, %g kg/m; %d CAFEs of 1.4 kg\n",
              rig.name.c_str(), rig.span_m, rig.supports_m.size(), rig.cables.count, rig.cables.pretension_N,
              rig.axial_stiffness_N(), rig.cables.mass_per_m_kg, n);
  for (const bool self_weight : {true, false}) {
    cafes::Rig r = rig;
    if (!self_weight) r.cables.mass_per_m_kg = 0;
    std::vector<double> ms;
    cafes::SagResult res;
    for (int s = 0; s < solves; ++s) {
      const auto t0 = std::chrono::steady_clock::now();
      res = cafes::solve_sag_elastic(r, loads);
      const auto t1 = std::chrono::steady_clock::now();
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    std::printf("%s: median %.3f ms per solve (p10 %.3f, p90 %.3f, %d solves), %d Newton iterations, "
                "converged %s, max sag %.2f mm, max tension %.1f N per cable\n",
                self_weight ? "with self-weight   " : "without self-weight", median(ms), ms[ms.size() / 10],
                ms[ms.size() * 9 / 10], solves, res.iterations, res.converged ? "yes" : "NO", res.max_sag_m * 1000,
                res.max_tension_total_N / r.cables.count);
    if (!self_weight) {
      std::printf("  closed form M/H, H = solved span tension: max deviation %.2e (relative)\n",
                  closed_form_deviation(r, loads, res, true));
      std::printf("  closed form M/H, H = pretension:         max deviation %.2e (relative; the cable's stretch "
                  "raises the tension)\n",
                  closed_form_deviation(r, loads, res, false));
    }
  }
  // Small problems, as the planner and the design optimiser call them in loops.
  for (const char* name : {"epfl-1.5m.json", "greenhouse-12m.json"}) {
    const cafes::Rig small = cafes::load_rig_file(std::string(CAFES_SOURCE_DIR) + "/data/rigs/" + name);
    const std::vector<cafes::PointLoad> two{{small.span_m / 3, 1.4}, {small.span_m * 2 / 3, 1.4}};
    std::vector<double> us;
    const int reps = 2000;
    for (int s = 0; s < 20; ++s) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < reps / 20; ++k) cafes::solve_sag(small, two);
      const auto t1 = std::chrono::steady_clock::now();
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / (reps / 20));
    }
    std::printf("%s, 2 CAFEs, %s model: median %.1f us per solve\n", small.name.c_str(),
                cafes::to_string(small.sag_model), median(us));
  }
  return 0;
}
