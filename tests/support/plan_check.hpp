#pragma once
// A plain check of a PlanResult against its Scenario, from the clamp commands alone
// (trajectories rebuilt with models/kinematics): command rules, non-crossing at every
// breakpoint, travel range and zones, each task done at its position while
// stationary, precedence, release, due. Header-only: used by the benches and the
// tests (the product's full verifier is planner/motion/verify.cpp).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "cafes/models/kinematics.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"

namespace cafes::check {

inline std::vector<std::string> check_plan(const Scenario& sc, const PlanResult& r, double tol = 1e-6) {
  std::vector<std::string> bad;
  auto say = [&](const std::string& s) {
    if (bad.size() < 20) bad.push_back(s);
  };
  const int n = static_cast<int>(sc.cafes.size());
  const ClampTiming timing{sc.rig.drive.speed_mps, sc.rig.clamp.switch_time_s, sc.rig.clamp.engage_delay_s};
  double horizon = r.makespan_s;
  for (const auto& cmds : r.commands)
    for (const auto& c : cmds) horizon = std::max(horizon, c.t_s + timing.engage_delay_s);
  std::vector<std::vector<Knot>> traj(n);
  std::vector<double> times{0.0, horizon};
  for (int c = 0; c < n; ++c) {
    for (const std::string& v : command_rule_violations(r.commands[c], timing, sc.cafes[c].ready_s))
      say("CAFE " + sc.cafes[c].id + ": " + v);
    if (!r.commands[c].empty() && r.commands[c].back().clamp != ClampState::stationary)
      say("CAFE " + sc.cafes[c].id + ": does not end stationary");
    traj[c] = trajectory_from_commands(sc.cafes[c].position_m, r.commands[c], timing, horizon);
    for (const Knot& k : traj[c]) times.push_back(k.t_s);
  }
  std::sort(times.begin(), times.end());
  for (double t : times) {
    for (int c = 0; c < n; ++c) {
      const double x = position_at(traj[c], t);
      double lo = sc.rig.travel_min_m, hi = sc.rig.travel_max_m;
      if (sc.cafes[c].has_zone) lo = std::max(lo, sc.cafes[c].zone_min_m), hi = std::min(hi, sc.cafes[c].zone_max_m);
      if (x < lo - tol || x > hi + tol) {
        std::ostringstream os;
        os << "CAFE " << sc.cafes[c].id << " at " << x << " m outside [" << lo << ", " << hi << "] at t=" << t;
        say(os.str());
      }
      if (c + 1 < n) {
        const double g = 0.5 * (sc.cafes[c].length_m + sc.cafes[c + 1].length_m) + sc.rig.min_gap_m;
        const double d = position_at(traj[c + 1], t) - x;
        if (d < g - tol) {
          std::ostringstream os;
          os << "CAFEs " << sc.cafes[c].id << "," << sc.cafes[c + 1].id << " only " << d << " m apart (need " << g
             << ") at t=" << t;
          say(os.str());
        }
      }
    }
  }
  // drive capacity: count moving CAFEs on every elementary interval
  if (sc.rig.drive.max_clamped) {
    for (std::size_t i = 0; i + 1 < times.size(); ++i) {
      const double a = times[i], b = times[i + 1];
      if (b - a < 1e-9) continue;
      const double m = 0.5 * (a + b);
      int moving = 0;
      for (int c = 0; c < n; ++c)
        if (std::abs(position_at(traj[c], m + 1e-7) - position_at(traj[c], m - 1e-7)) > 1e-12) ++moving;
      if (moving > *sc.rig.drive.max_clamped) say("more than max_clamped CAFEs moving at t=" + std::to_string(m));
    }
  }
  double mk = 0;
  for (std::size_t j = 0; j < sc.tasks.size(); ++j) {
    const TaskSpec& t = sc.tasks[j];
    const TaskTiming& tt = r.tasks[j];
    mk = std::max(mk, tt.end_s);
    const int k = static_cast<int>(tt.cafes.size());
    const int crew = t.kind == TaskKind::mirror ? 2 : (t.cafes.empty() ? t.crew : static_cast<int>(t.cafes.size()));
    if (k != crew) {
      say("task " + t.id + ": crew size wrong");
      continue;
    }
    for (int i = 0; i + 1 < k; ++i)
      if (tt.cafes[i + 1] != tt.cafes[i] + 1) say("task " + t.id + ": members not neighbours");
    if (!t.cafes.empty() && t.cafes != tt.cafes) say("task " + t.id + ": not done by its named CAFEs");
    if (tt.start_s < t.release_s - tol) say("task " + t.id + ": starts before its release");
    if (t.due_s && tt.end_s > *t.due_s + tol) say("task " + t.id + ": ends after its due time");
    for (int q : t.after)
      if (tt.start_s < r.tasks[q].end_s - tol) say("task " + t.id + ": starts before " + sc.tasks[q].id + " ends");
    auto still_at = [&](int c, double x, double a, double b, const char* what) {
      for (double s : {a, 0.5 * (a + b), b})
        if (std::abs(position_at(traj[c], s) - x) > tol) {
          std::ostringstream os;
          os << "task " << t.id << " (" << what << "): CAFE " << sc.cafes[c].id << " at "
             << position_at(traj[c], s) << " m, not " << x << " m at t=" << s;
          say(os.str());
          return;
        }
      for (const Knot& kn : traj[c])
        if (kn.t_s > a + tol && kn.t_s < b - tol && std::abs(kn.position_m - x) > tol) say("task " + t.id + ": moves during dwell");
    };
    for (int i = 0; i < k; ++i) {
      const int c = tt.cafes[i];
      const double off = (i - (k - 1) / 2.0);
      if (t.kind == TaskKind::visit) {
        still_at(c, t.position_m + off * t.separation_m, tt.start_s, tt.end_s, "dwell");
        if (std::abs(tt.end_s - tt.start_s - t.duration_s) > tol) say("task " + t.id + ": wrong dwell length");
      } else if (t.kind == TaskKind::carry) {
        still_at(c, t.position_m + off * t.separation_m, tt.start_s, tt.pick_end_s, "pick");
        still_at(c, t.to_m + off * t.separation_m, tt.place_start_s, tt.end_s, "place");
        if (std::abs(tt.pick_end_s - tt.start_s - t.duration_s) > tol) say("task " + t.id + ": wrong pick length");
        if (std::abs(tt.end_s - tt.place_start_s - t.place_duration_s) > tol) say("task " + t.id + ": wrong place length");
        // between: members keep their offsets
        for (double s = tt.pick_end_s; s <= tt.place_start_s; s += std::max(1e-3, (tt.place_start_s - tt.pick_end_s) / 16)) {
          const double d = position_at(traj[tt.cafes[i]], s) - position_at(traj[tt.cafes[0]], s);
          if (std::abs(d - i * t.separation_m) > tol) {
            say("task " + t.id + ": carry members do not keep their offsets");
            break;
          }
        }
      } else {
        const double sgn = i == 0 ? -1 : 1;
        const double a = position_at(traj[c], tt.start_s), b = position_at(traj[c], tt.end_s);
        if (std::abs(a - (t.position_m + sgn * t.from_separation_m / 2)) > tol ||
            std::abs(b - (t.position_m + sgn * t.to_separation_m / 2)) > tol)
          say("task " + t.id + ": mirror start or end positions wrong");
        for (double s = tt.start_s; s <= tt.end_s; s += std::max(1e-3, (tt.end_s - tt.start_s) / 16)) {
          const double m2 = position_at(traj[tt.cafes[0]], s) + position_at(traj[tt.cafes[1]], s);
          if (std::abs(m2 - 2 * t.position_m) > tol) {
            say("task " + t.id + ": mirror not symmetric");
            break;
          }
        }
      }
    }
  }
  // one task at a time per CAFE
  for (int c = 0; c < n; ++c) {
    std::vector<std::pair<double, double>> iv;
    for (const auto& tt : r.tasks)
      if (std::find(tt.cafes.begin(), tt.cafes.end(), c) != tt.cafes.end()) iv.push_back({tt.start_s, tt.end_s});
    std::sort(iv.begin(), iv.end());
    for (std::size_t i = 1; i < iv.size(); ++i)
      if (iv[i].first < iv[i - 1].second - tol) say("CAFE " + sc.cafes[c].id + ": two tasks overlap");
  }
  if (std::abs(mk - r.makespan_s) > tol) say("makespan is not the latest task end");
  return bad;
}

}  // namespace cafes::check
