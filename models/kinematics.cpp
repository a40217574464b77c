#include "cafes/models/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cafes/core/error.hpp"

namespace cafes {

int direction(ClampState state) {
  switch (state) {
    case ClampState::lower: return -1;
    case ClampState::stationary: return 0;
    case ClampState::upper: return 1;
  }
  return 0;
}

const char* to_string(ClampState state) {
  switch (state) {
    case ClampState::lower: return "lower";
    case ClampState::stationary: return "stationary";
    case ClampState::upper: return "upper";
  }
  return "?";
}

std::optional<ClampState> clamp_state_from_string(const std::string& name) {
  if (name == "lower") return ClampState::lower;
  if (name == "stationary") return ClampState::stationary;
  if (name == "upper") return ClampState::upper;
  return std::nullopt;
}

bool is_adjacent(ClampState from, ClampState to) { return std::abs(direction(from) - direction(to)) == 1; }

double strand_speed_mps(double roller_radius_m, double roller_speed_rad_s) {
  CAFES_REQUIRE(roller_radius_m > 0 && roller_speed_rad_s > 0,
                "roller_radius_m = " << roller_radius_m << ", roller_speed_rad_s = " << roller_speed_rad_s);
  return roller_radius_m * roller_speed_rad_s;
}

std::pair<double, double> along_cable_to_xz(double s_m, double incline_rad) {
  return {s_m * std::cos(incline_rad), s_m * std::sin(incline_rad)};
}

std::vector<Knot> trajectory_from_commands(double x0_m, const std::vector<ClampCommand>& commands,
                                           const ClampTiming& timing, double t_end_s) {
  CAFES_REQUIRE(timing.speed_mps > 0, "speed_mps = " << timing.speed_mps);
  std::vector<Knot> knots{{0.0, x0_m}};
  double t = 0.0, x = x0_m;
  int vel = 0;
  double last_issue = -INFINITY;
  for (const ClampCommand& c : commands) {
    CAFES_REQUIRE(c.t_s >= last_issue, "command at " << c.t_s << " s after one at " << last_issue << " s");
    last_issue = c.t_s;
    const double effect = c.t_s + timing.engage_delay_s;
    if (effect > t) {
      x += vel * timing.speed_mps * (effect - t);
      t = effect;
      if (knots.back().t_s < t) knots.push_back({t, x});
    }
    vel = direction(c.clamp);
  }
  if (t_end_s > t) {
    x += vel * timing.speed_mps * (t_end_s - t);
    knots.push_back({t_end_s, x});
  }
  return knots;
}

namespace {

/// Position at t between two neighbouring knots a.t_s <= t < b.t_s.
double between(const Knot& a, const Knot& b, double t_s) {
  if (b.t_s <= a.t_s) return b.position_m;
  return a.position_m + (b.position_m - a.position_m) * (t_s - a.t_s) / (b.t_s - a.t_s);
}

}  // namespace

double position_at(const std::vector<Knot>& knots, double t_s) {
  CAFES_REQUIRE(!knots.empty(), "empty trajectory");
  if (t_s <= knots.front().t_s) return knots.front().position_m;
  if (t_s >= knots.back().t_s) return knots.back().position_m;
  std::size_t lo = 0, hi = knots.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (knots[mid].t_s <= t_s ? lo : hi) = mid;
  }
  return between(knots[lo], knots[hi], t_s);
}

double PositionCursor::operator()(double t_s) {
  const std::vector<Knot>& k = *k_;
  if (t_s <= k.front().t_s || t_s >= k.back().t_s) return position_at(k, t_s);
  if (hi_ == 0) {
    hi_ = static_cast<std::size_t>(
        std::upper_bound(k.begin(), k.end(), t_s, [](double x, const Knot& a) { return x < a.t_s; }) - k.begin());
  }
  while (k[hi_].t_s <= t_s) ++hi_;  // the first knot after t, as position_at's bisection ends
  return between(k[hi_ - 1], k[hi_], t_s);
}

std::vector<std::string> command_rule_violations(const std::vector<ClampCommand>& commands,
                                                 const ClampTiming& timing, double earliest_s) {
  std::vector<std::string> out;
  char buf[256];
  ClampState state = ClampState::stationary;
  const double tol = 1e-9;
  for (std::size_t i = 0; i < commands.size(); ++i) {
    const ClampCommand& c = commands[i];
    if (c.t_s < earliest_s - tol) {
      std::snprintf(buf, sizeof buf, "command %zu at %.6g s is before the earliest allowed time %.6g s", i, c.t_s,
                    earliest_s);
      out.emplace_back(buf);
    }
    if (i > 0 && c.t_s - commands[i - 1].t_s < timing.switch_time_s - tol) {
      std::snprintf(buf, sizeof buf, "commands %zu and %zu are %.6g s apart, less than the switch time %.6g s", i - 1,
                    i, c.t_s - commands[i - 1].t_s, timing.switch_time_s);
      out.emplace_back(buf);
    }
    if (c.clamp == state) {
      std::snprintf(buf, sizeof buf, "command %zu at %.6g s repeats the current clamp \"%s\"", i, c.t_s,
                    to_string(state));
      out.emplace_back(buf);
    } else if (!is_adjacent(state, c.clamp)) {
      std::snprintf(buf, sizeof buf,
                    "command %zu at %.6g s goes from \"%s\" to \"%s\": the cam order lower-stationary-upper needs "
                    "\"stationary\" in between",
                    i, c.t_s, to_string(state), to_string(c.clamp));
      out.emplace_back(buf);
    }
    state = c.clamp;
  }
  return out;
}

}  // namespace cafes
