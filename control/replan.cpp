#include "cafes/control/replan.hpp"

#include <algorithm>

namespace cafes::control {

namespace {

/// Where each CAFE's centre can be at all (zones, travel range, the neighbours' bodies and
/// gaps), m.
struct Reach {
  std::vector<double> lo, hi;
};

double zone_lo(const Scenario& s, int i) {
  return s.cafes[i].has_zone ? std::max(s.rig.travel_min_m, s.cafes[i].zone_min_m) : s.rig.travel_min_m;
}
double zone_hi(const Scenario& s, int i) {
  return s.cafes[i].has_zone ? std::min(s.rig.travel_max_m, s.cafes[i].zone_max_m) : s.rig.travel_max_m;
}

Reach reach_of(const Scenario& s) {
  const int n = static_cast<int>(s.cafes.size());
  Reach r{std::vector<double>(n), std::vector<double>(n)};
  for (int i = 0; i < n; ++i) r.lo[i] = i > 0 ? std::max(zone_lo(s, i), r.lo[i - 1] + s.required_distance_m(i - 1, i)) : zone_lo(s, i);
  for (int i = n - 1; i >= 0; --i) {
    r.hi[i] = i + 1 < n ? std::min(zone_hi(s, i), r.hi[i + 1] - s.required_distance_m(i, i + 1)) : zone_hi(s, i);
  }
  return r;
}

}  // namespace

bool reachable(const Scenario& s, const TaskSpec& task, const std::vector<bool>& lost) {
  const Reach reach = reach_of(s);
  const int n = static_cast<int>(s.cafes.size());
  const int k = task.kind == TaskKind::mirror ? 2 : std::max(1, task.crew);
  std::vector<double> places;  // member m's places: k per phase
  const auto phase = [&](double centre, double separation) {
    for (int m = 0; m < k; ++m) places.push_back(centre + Scenario::member_offset_m(m, k, separation));
  };
  if (task.kind == TaskKind::mirror) {
    phase(task.position_m, task.from_separation_m);
    phase(task.position_m, task.to_separation_m);
  } else {
    phase(task.position_m, task.separation_m);
    if (task.kind == TaskKind::carry) phase(task.to_m, task.separation_m);
  }
  const auto block_can = [&](int first) {
    for (int m = 0; m < k; ++m) {
      if (lost[first + m]) return false;
      for (std::size_t p = m; p < places.size(); p += k) {
        if (places[p] < reach.lo[first + m] - 1e-9 || places[p] > reach.hi[first + m] + 1e-9) return false;
      }
    }
    return true;
  };
  if (!task.cafes.empty()) return block_can(task.cafes.front());
  for (int first = 0; first + k <= n; ++first) {
    if (block_can(first)) return true;
  }
  return false;
}

/// Least squares under x_{i+1} − x_i ≥ g_i is isotonic regression of y_i = x_i − (the sum of
/// the g left of i): pool adjacent violators, a fixed CAFE weighing 10⁹ times a free one.
std::vector<double> feasible_start(const Scenario& s, const std::vector<bool>& fixed) {
  const int n = static_cast<int>(s.cafes.size());
  std::vector<double> offset(n, 0.0);
  for (int i = 1; i < n; ++i) offset[i] = offset[i - 1] + s.required_distance_m(i - 1, i);
  struct Block {
    double sum_wy, sum_w;
    int count;
    double value() const { return sum_wy / sum_w; }
  };
  std::vector<Block> blocks;
  for (int i = 0; i < n; ++i) {
    const double w = fixed[i] ? 1e9 : 1.0;
    blocks.push_back({w * (s.cafes[i].position_m - offset[i]), w, 1});
    // (a pair exactly at the limit, to rounding, is no violation)
    while (blocks.size() > 1 && blocks[blocks.size() - 2].value() > blocks.back().value() + 1e-12) {
      const Block b = blocks.back();
      blocks.pop_back();
      blocks.back().sum_wy += b.sum_wy, blocks.back().sum_w += b.sum_w, blocks.back().count += b.count;
    }
  }
  std::vector<double> x;
  for (const Block& b : blocks) {
    for (int m = 0; m < b.count; ++m) {
      const int i = static_cast<int>(x.size());
      const bool kept = fixed[i] || b.count == 1;  // (exactly: no round trip through y)
      x.push_back(kept ? s.cafes[i].position_m : std::clamp(b.value() + offset[i], zone_lo(s, i), zone_hi(s, i)));
    }
  }
  return x;
}

}  // namespace cafes::control
