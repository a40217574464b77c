#pragma once
// The large planning scenario of the benchmarks and the signal test, as a
// `cafes.scenario/1` document (generated deterministically): n CAFEs (0.3 m long, 5 m
// apart) on a line of 5·n m at 0.5 m/s, 0.3 s switch, 0.15 s engage delay, at most n/2 on
// the moving strands; tasks of 5–30 s at uniform positions, 5 % cooperative pairs, 1 %
// carries of up to 5 m, 20 % with release times, 5 % after a nearby earlier task.
// 40 CAFEs × 4,000 tasks is the original 200 m benchmark.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "cafes/core/splitmix64.hpp"

namespace cafes::test {

inline nlohmann::json large_scenario_json(int n_cafes, int n_tasks, std::uint64_t seed = 20260101) {
  using nlohmann::json;
  SplitMix64 g{seed};
  const double line = 5.0 * n_cafes;
  auto r2 = [](double x) { return std::round(x * 100) / 100; };
  json rig = {{"format", "cafes.rig/1"},
              {"name", "line-" + std::to_string(static_cast<int>(line)) + "m"},
              {"span_m", line},
              {"travel_m", {0.5, line - 0.5}},
              {"min_gap_m", 0.05},
              {"drive", {{"speed_mps", 0.5}, {"max_clamped", std::max(1, n_cafes / 2)}}},
              {"clamp", {{"switch_time_s", 0.3}, {"engage_delay_s", 0.15}}},
              {"cables", {{"count", 6}, {"pretension_N", 588.6}, {"stiffness_N_per_m", 18148.5}, {"EA_N", 27222.75}}},
              {"sag_model", "paper"}};
  json cafes = json::array();
  for (int c = 0; c < n_cafes; ++c)
    cafes.push_back({{"id", "c" + std::to_string(c + 1)}, {"position_m", 2.5 + 5.0 * c}, {"length_m", 0.3}});
  json tasks = json::array();
  for (int j = 0; j < n_tasks; ++j) {
    json t = {{"id", "t" + std::to_string(j + 1)}};
    const double x = r2(g.uniform(1.5, line - 1.5));
    t["position_m"] = x;
    t["duration_s"] = std::round(g.uniform(5, 30));
    const int kind = g.below(100);
    if (kind < 5) {
      t["cafes"] = 2;
      t["separation_m"] = 0.6;
    } else if (kind < 6) {
      double to = r2(std::clamp(x + g.uniform(-5, 5), 1.5, line - 1.5));
      if (std::abs(to - x) < 0.5) to = x + (x < line / 2 ? 1 : -1);
      t["kind"] = "carry";
      t["cafes"] = 2;
      t["separation_m"] = 0.6;
      t["to_m"] = to;
      t["place_duration_s"] = 5;
      t["payload_kg"] = 0.5;
    }
    if (g.below(100) < 20) t["release_s"] = std::round(g.uniform(0, 600));
    if (j > 0 && g.below(100) < 5) t["after"] = {"t" + std::to_string(j - g.below(std::min(j, 20)))};
    tasks.push_back(t);
  }
  return {{"format", "cafes.scenario/1"},
          {"name", "large-" + std::to_string(n_cafes) + "x" + std::to_string(n_tasks)},
          {"rig", rig},
          {"cafes", cafes},
          {"tasks", tasks}};
}

}  // namespace cafes::test
