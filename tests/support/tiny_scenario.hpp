#pragma once
// Tiny random scenarios for the exact brute-force oracle (tests/support/brute_force.hpp):
// 1-3 CAFEs, 2-7 tasks, integral data at speed 1 (the grid the brute force is exact on),
// with switch time, engage delay, ready times, zones, drive capacity, crews, fixed CAFEs,
// releases and precedence.
#include <cstdint>
#include <string>

#include "cafes/core/splitmix64.hpp"
#include "cafes/planner/motion/scenario.hpp"

namespace cafes::test {

/// The scenario of `seed` (deterministic).
inline Scenario tiny_scenario(std::uint64_t seed) {
  SplitMix64 g{seed * 7919 + 17};
  Scenario s;
  s.name = "tiny-" + std::to_string(seed);
  const int n = g.in(1, 3);
  const int L = g.in(5, 7);
  s.rig.travel_min_m = 0;
  s.rig.travel_max_m = L;
  s.rig.span_m = L;
  s.rig.min_gap_m = g.in(1, 2);
  s.rig.drive.speed_mps = 1;
  s.rig.drive.max_clamped.reset();
  if (n >= 2 && g.chance(0.3)) s.rig.drive.max_clamped = 1;
  s.rig.clamp.switch_time_s = g.in(0, 1);
  s.rig.clamp.engage_delay_s = g.chance(0.3) ? 1 : 0;
  // start positions: spread over the line, at least the gap apart
  const int gap = static_cast<int>(s.rig.min_gap_m);
  int lo = 0;
  for (int c = 0; c < n; ++c) {
    const int room = L - (n - 1 - c) * gap;
    const int x = g.in(lo, std::max(lo, std::min(room, lo + 2)));
    CafeSpec cs;
    cs.id = "c" + std::to_string(c);
    cs.position_m = x;
    cs.ready_s = g.chance(0.2) ? 1 : 0;
    s.cafes.push_back(cs);
    lo = x + gap;
  }
  if (lo - gap > L) s.cafes.resize(1);  // could not place them all
  const int nc = static_cast<int>(s.cafes.size());
  if (nc >= 2 && g.chance(0.3)) {
    const int c = g.in(0, nc - 1);
    s.cafes[c].has_zone = true;
    s.cafes[c].zone_min_m = c == 0 ? 0 : s.cafes[c].position_m - 1;
    s.cafes[c].zone_max_m = c == nc - 1 ? L : s.cafes[c].position_m + 2;
  }
  const int maxm = nc == 3 ? 5 : nc == 2 ? 6 : 7;
  const int m = g.in(2, maxm);
  for (int j = 0; j < m; ++j) {
    TaskSpec t;
    t.id = "t" + std::to_string(j);
    t.position_m = g.in(0, L);
    t.duration_s = g.in(1, 3);
    if (nc >= 2 && g.chance(0.2)) {
      t.crew = 2;
      t.separation_m = 2 * g.in(1, 2);
      if (t.separation_m < s.rig.min_gap_m) t.separation_m = 2;
      t.position_m = g.in(static_cast<int>(t.separation_m / 2), L - static_cast<int>(t.separation_m / 2));
    } else if (nc >= 2 && g.chance(0.15)) {
      t.cafes = {g.in(0, nc - 1)};
    }
    if (g.chance(0.25)) t.release_s = g.in(1, 3);
    if (j > 0 && g.chance(0.2)) t.after = {g.in(0, j - 1)};
    s.tasks.push_back(t);
  }
  return s;
}


}  // namespace cafes::test
