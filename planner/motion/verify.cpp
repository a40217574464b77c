// The independent verifier. It re-derives every CAFE's motion from its clamp commands
// (its own integration, not the planner's nor models/kinematics), then checks every
// rule of docs/planning.md on the piecewise-linear motion exactly: the extremes of a
// piecewise-linear function (and of the difference of two) lie at breakpoints, so
// checking at the union of breakpoints checks all times.
#include "cafes/planner/motion/verify.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "cafes/core/parallel.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/core/version.hpp"

namespace cafes {

namespace {

constexpr double kTolT = 1e-6 * (1 + 1e-6);  // s: 1 µs (a step of the schedule's grid) and the float noise of a difference
constexpr double kTolX = 1e-6;  // m

std::string f(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", x);  // times to the µs
  return buf;
}

int dir_of(ClampState s) { return s == ClampState::upper ? 1 : s == ClampState::lower ? -1 : 0; }
const char* name_of(ClampState s) {
  return s == ClampState::upper ? "upper" : s == ClampState::lower ? "lower" : "stationary";
}

/// Motion re-derived from commands: x(t) piecewise linear, constant before the first
/// and after the last breakpoint (the last segment's velocity is `tail_v`).
struct Motion {
  std::vector<double> t, x;  // breakpoints
  double tail_v = 0;         // velocity after the last breakpoint (nonzero: never stops)

  double at(double time) const {
    if (time <= t.front()) return x.front();
    if (time >= t.back()) return x.back() + tail_v * (time - t.back());
    return between(static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin()), time);
  }
  /// x at `time`, t[hi − 1] <= time < t[hi].
  double between(std::size_t hi, double time) const {
    const std::size_t lo = hi - 1;
    if (t[hi] <= t[lo]) return x[hi];
    return x[lo] + (x[hi] - x[lo]) * (time - t[lo]) / (t[hi] - t[lo]);
  }
  /// at() for times that never decrease: the same value, found by walking on from the
  /// breakpoint found last (the first found by binary search, as at() does).
  class Cursor {
   public:
    explicit Cursor(const Motion& m) : m_(m) {}
    double at(double time) {
      const auto& t = m_.t;
      if (time <= t.front() || time >= t.back()) return m_.at(time);
      if (hi_ == 0) hi_ = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin());
      while (t[hi_] <= time) ++hi_;  // the first breakpoint after `time`, as at() finds it
      return m_.between(hi_, time);
    }

   private:
    const Motion& m_;
    std::size_t hi_ = 0;
  };
  /// Breakpoints strictly inside (a, b).
  std::vector<double> inside(double a, double b) const {
    auto from = std::upper_bound(t.begin(), t.end(), a);
    auto to = std::lower_bound(from, t.end(), b);
    return {from, to};
  }
};

/// A schedule's own knots (what it claims), evaluated the way docs/planning.md ("What a schedule means") says.
double knots_at(const std::vector<Knot>& k, double time) {
  if (k.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (time <= k.front().t_s) return k.front().position_m;
  if (time >= k.back().t_s) return k.back().position_m;
  // the first knot at or after `time` (knots are in time order, checked before)
  const std::size_t i = static_cast<std::size_t>(
      std::lower_bound(k.begin() + 1, k.end(), time, [](const Knot& a, double x) { return a.t_s < x; }) - k.begin());
  const double dt = k[i].t_s - k[i - 1].t_s;
  if (dt <= 0) return k[i].position_m;
  return k[i - 1].position_m + (k[i].position_m - k[i - 1].position_m) * (time - k[i - 1].t_s) / dt;
}

struct Entry {
  int cafe;
  const ScheduledTask* e;
};

class Verifier {
 public:
  Verifier(const Scenario& sc, const Schedule& s) : sc_(sc), s_(s) {}

  std::vector<Violation> run() {
    match_cafes();
    check_rig();
    for (std::size_t c = 0; c < sc_.cafes.size(); ++c) check_commands(static_cast<int>(c));
    check_range();
    check_non_crossing();
    check_capacity();
    check_stagger();
    check_tasks();
    check_one_at_a_time();
    check_makespan();
    check_sag();
    std::stable_sort(out_.begin(), out_.end(), [](const Violation& a, const Violation& b) { return a.t_s < b.t_s; });
    return out_;
  }

 private:
  const Scenario& sc_;
  const Schedule& s_;
  std::vector<Violation> out_;
  std::vector<const CafeSchedule*> sched_;     // per scenario CAFE (nullptr: missing)
  std::vector<std::vector<ClampCommand>> cmds_;  // sorted by time
  std::vector<Motion> motion_;
  std::map<std::string, std::vector<Entry>> entries_;  // task id → entries
  std::map<std::string, int> task_of_;                 // task id → Scenario::tasks index

  int task_index(const std::string& task) const {
    const auto it = task_of_.find(task);
    return it == task_of_.end() ? -1 : it->second;
  }

  void add(const std::string& rule, int cafe, const std::string& task, double t, const std::string& msg) {
    out_.push_back({rule, cafe >= 0 ? sc_.cafes[cafe].id : "", task, t, msg});
  }
  const std::string& id(int c) const { return sc_.cafes[c].id; }
  double v() const { return sc_.rig.drive.speed_mps; }
  double delay() const { return sc_.rig.clamp.engage_delay_s; }

  void match_cafes() {
    const std::size_t n = sc_.cafes.size();
    for (std::size_t j = 0; j < sc_.tasks.size(); ++j) task_of_.emplace(sc_.tasks[j].id, static_cast<int>(j));
    sched_.assign(n, nullptr);
    for (const CafeSchedule& cs : s_.cafes) {
      const int c = sc_.cafe_index(cs.id);
      if (c < 0) {
        out_.push_back({"cafes", cs.id, "", 0, "the schedule has CAFE \"" + cs.id + "\", which the scenario does not"});
        continue;
      }
      if (sched_[c]) {
        add("cafes", c, "", 0, "CAFE \"" + cs.id + "\" appears twice in the schedule");
        continue;
      }
      sched_[c] = &cs;
    }
    cmds_.assign(n, {});
    motion_.assign(n, {});
    for (std::size_t c = 0; c < n; ++c) {
      const int ci = static_cast<int>(c);
      if (!sched_[c]) {
        add("cafes", ci, "", 0, "CAFE \"" + id(ci) + "\" of the scenario is missing from the schedule");
      } else {
        cmds_[c] = sched_[c]->commands;
        for (const ScheduledTask& e : sched_[c]->tasks) entries_[e.task].push_back({ci, &e});
      }
      for (std::size_t k = 1; k < cmds_[c].size(); ++k) {
        if (cmds_[c][k].t_s < cmds_[c][k - 1].t_s) {
          add("command-order", ci, "", cmds_[c][k].t_s,
              "command " + std::to_string(k) + " at " + f(cmds_[c][k].t_s) + " s comes after one at " +
                  f(cmds_[c][k - 1].t_s) + " s: commands must be in time order");
          break;
        }
      }
      std::stable_sort(cmds_[c].begin(), cmds_[c].end(),
                       [](const ClampCommand& a, const ClampCommand& b) { return a.t_s < b.t_s; });
      // integrate: stationary at the start position until the first effect
      Motion& m = motion_[c];
      double t = 0, x = sc_.cafes[c].position_m;
      if (!cmds_[c].empty()) t = std::min(0.0, cmds_[c].front().t_s + delay());
      m.t.push_back(t);
      m.x.push_back(x);
      int vel = 0;
      for (const ClampCommand& k : cmds_[c]) {
        const double eff = k.t_s + delay();
        x += vel * v() * (eff - t);
        t = eff;
        if (m.t.back() < t) {
          m.t.push_back(t);
          m.x.push_back(x);
        } else {
          m.x.back() = x;
        }
        vel = dir_of(k.clamp);
      }
      m.tail_v = vel * v();
    }
  }

  void check_rig() {
    if (s_.speed_mps > 0 && std::abs(s_.speed_mps - v()) > 1e-12 * v()) {
      add("rig", -1, "", 0, "the schedule was made for a drive speed of " + f(s_.speed_mps) +
                                " m/s, the scenario's rig runs at " + f(v()) + " m/s");
    }
    if (s_.speed_mps > 0 && (std::abs(s_.switch_time_s - sc_.rig.clamp.switch_time_s) > 1e-12 ||
                             std::abs(s_.engage_delay_s - delay()) > 1e-12)) {
      add("rig", -1, "", 0,
          "the schedule was made for switch time " + f(s_.switch_time_s) + " s / engage delay " +
              f(s_.engage_delay_s) + " s, the rig's clamp has " + f(sc_.rig.clamp.switch_time_s) + " s / " +
              f(delay()) + " s");
    }
  }

  void check_commands(int c) {
    const auto& cmds = cmds_[c];
    const double ready = sc_.cafes[c].ready_s;
    ClampState state = ClampState::stationary;
    for (std::size_t k = 0; k < cmds.size(); ++k) {
      const ClampCommand& cmd = cmds[k];
      if (cmd.t_s < ready - kTolT) {
        add("ready", c, "", cmd.t_s,
            "command at " + f(cmd.t_s) + " s is before the CAFE is ready at " + f(ready) + " s");
      }
      if (k > 0 && cmd.t_s - cmds[k - 1].t_s < sc_.rig.clamp.switch_time_s - kTolT) {
        add("switch-time", c, "", cmd.t_s,
            "commands at " + f(cmds[k - 1].t_s) + " s and " + f(cmd.t_s) + " s are " + f(cmd.t_s - cmds[k - 1].t_s) +
                " s apart, less than the switch time " + f(sc_.rig.clamp.switch_time_s) + " s");
      }
      if (cmd.clamp == state) {
        add("cam-order", c, "", cmd.t_s,
            "command at " + f(cmd.t_s) + " s repeats the clamp already held (\"" + name_of(state) + "\")");
      } else if (std::abs(dir_of(cmd.clamp) - dir_of(state)) != 1) {
        add("cam-order", c, "", cmd.t_s,
            "command at " + f(cmd.t_s) + " s goes from \"" + name_of(state) + "\" to \"" + name_of(cmd.clamp) +
                "\": the cam order lower-stationary-upper needs \"stationary\" in between");
      }
      state = cmd.clamp;
    }
    if (state != ClampState::stationary) {
      add("ends-moving", c, "", cmds.back().t_s,
          "the last command (at " + f(cmds.back().t_s) + " s) leaves the CAFE on the \"" + name_of(state) +
              "\" strand: it never stops");
    }
    // the schedule's knots against the motion the commands produce
    if (!sched_[c]) return;
    const auto& knots = sched_[c]->trajectory;
    if (knots.empty()) {
      add("trajectory", c, "", 0, "the trajectory has no knots");
      return;
    }
    for (std::size_t k = 1; k < knots.size(); ++k) {
      if (knots[k].t_s < knots[k - 1].t_s) {
        add("trajectory", c, "", knots[k].t_s,
            "trajectory knot " + std::to_string(k) + " at " + f(knots[k].t_s) + " s comes before the previous one");
        return;
      }
    }
    std::vector<double> times = motion_[c].t;
    for (const Knot& k : knots) times.push_back(k.t_s);
    times.push_back(std::max(s_.makespan_s, 0.0));
    std::sort(times.begin(), times.end());
    for (double t : times) {
      const double want = motion_[c].at(t), have = knots_at(knots, t);
      if (!(std::abs(want - have) <= kTolX)) {
        add("trajectory", c, "", t,
            "the trajectory says " + f(have) + " m at " + f(t) + " s, the commands put the CAFE at " + f(want) + " m");
        return;
      }
    }
  }

  /// End of what must be checked in time: the makespan, every effect, every entry.
  double horizon() const {
    double h = std::max(0.0, s_.makespan_s);
    for (const Motion& m : motion_) h = std::max(h, m.t.back());
    for (const auto& [task, es] : entries_) {
      for (const Entry& e : es) h = std::max(h, e.e->end_s);
    }
    return h;
  }

  void check_range() {
    const double end = horizon();
    for (std::size_t ci = 0; ci < motion_.size(); ++ci) {
      const int c = static_cast<int>(ci);
      const Motion& m = motion_[c];
      const CafeSpec& cs = sc_.cafes[c];
      bool travel_done = false, zone_done = false;
      for (std::size_t i = 0; i <= m.t.size(); ++i) {  // every breakpoint, then the end
        const double t = i < m.t.size() ? m.t[i] : end;
        const double x = m.at(t);
        if (!travel_done && (x < sc_.rig.travel_min_m - kTolX || x > sc_.rig.travel_max_m + kTolX)) {
          add("travel", c, "", t,
              "at " + f(x) + " m, outside the rig's travel range [" + f(sc_.rig.travel_min_m) + ", " +
                  f(sc_.rig.travel_max_m) + "] m");
          travel_done = true;
        }
        if (!zone_done && cs.has_zone && (x < cs.zone_min_m - kTolX || x > cs.zone_max_m + kTolX)) {
          add("zone", c, "", t,
              "at " + f(x) + " m, outside its zone [" + f(cs.zone_min_m) + ", " + f(cs.zone_max_m) + "] m");
          zone_done = true;
        }
      }
    }
  }

  void check_non_crossing() {
    const double end = horizon();
    std::vector<double> times;
    for (std::size_t i = 0; i + 1 < motion_.size(); ++i) {
      const int a = static_cast<int>(i), b = a + 1;
      const double need = 0.5 * (sc_.cafes[a].length_m + sc_.cafes[b].length_m) + sc_.rig.min_gap_m;
      times.resize(motion_[a].t.size() + motion_[b].t.size());
      std::merge(motion_[a].t.begin(), motion_[a].t.end(), motion_[b].t.begin(), motion_[b].t.end(), times.begin());
      times.push_back(end);  // not before any breakpoint
      double first = std::numeric_limits<double>::quiet_NaN(), worst = std::numeric_limits<double>::infinity();
      double worst_t = 0;
      Motion::Cursor pa(motion_[a]), pb(motion_[b]);
      for (double t : times) {
        const double d = pb.at(t) - pa.at(t);
        if (d < need - kTolX) {
          if (std::isnan(first)) first = t;
          if (d < worst) worst = d, worst_t = t;
        }
      }
      if (!std::isnan(first)) {
        add("non-crossing", a, "", first,
            "\"" + id(a) + "\" and \"" + id(b) + "\" come within " + f(worst) + " m (centres, at " + f(worst_t) +
                " s); bodies and min_gap need " + f(need) + " m" + (worst < 0 ? ": they cross" : ""));
      }
    }
  }

  /// Intervals [on, off) during which each CAFE rides a moving strand.
  std::vector<std::pair<double, double>> moving_intervals(int c) const {
    std::vector<std::pair<double, double>> out;
    double on = std::numeric_limits<double>::quiet_NaN();
    for (const ClampCommand& k : cmds_[c]) {
      const double eff = k.t_s + delay();
      const bool moving = k.clamp != ClampState::stationary;
      if (moving && std::isnan(on)) on = eff;
      if (!moving && !std::isnan(on)) {
        out.emplace_back(on, eff);
        on = std::numeric_limits<double>::quiet_NaN();
      }
    }
    if (!std::isnan(on)) out.emplace_back(on, std::numeric_limits<double>::infinity());
    return out;
  }

  void check_capacity() {
    if (!sc_.rig.drive.max_clamped) return;
    const int cap = *sc_.rig.drive.max_clamped;
    struct Ev {
      double t;
      int delta;
      int cafe;
    };
    std::vector<Ev> ev;
    for (std::size_t c = 0; c < cmds_.size(); ++c) {
      for (const auto& [on, off] : moving_intervals(static_cast<int>(c))) {
        if (off - on <= kTolT) continue;
        ev.push_back({on, +1, static_cast<int>(c)});
        ev.push_back({off, -1, static_cast<int>(c)});
      }
    }
    // off before on at (nearly) the same instant: touching intervals do not overlap
    std::sort(ev.begin(), ev.end(), [](const Ev& a, const Ev& b) {
      if (std::abs(a.t - b.t) > kTolT) return a.t < b.t;
      return a.delta < b.delta;
    });
    std::set<int> on;
    bool over = false;
    for (const Ev& e : ev) {
      if (e.delta > 0) {
        on.insert(e.cafe);
      } else {
        on.erase(e.cafe);
      }
      const bool now_over = static_cast<int>(on.size()) > cap;
      if (now_over && !over) {
        std::string who;
        for (int c : on) who += (who.empty() ? "\"" : ", \"") + id(c) + "\"";
        add("capacity", e.cafe, "", e.t,
            std::to_string(on.size()) + " CAFEs on the moving strands at " + f(e.t) + " s (" + who +
                "), the drive allows " + std::to_string(cap));
      }
      over = now_over;
    }
  }

  void check_stagger() {
    const double st = sc_.options.stagger_s;
    if (st <= 0) return;
    std::vector<std::pair<double, int>> ons;  // clamp-on command times
    for (std::size_t c = 0; c < cmds_.size(); ++c) {
      ClampState state = ClampState::stationary;
      for (const ClampCommand& k : cmds_[c]) {
        if (state == ClampState::stationary && k.clamp != ClampState::stationary) {
          ons.emplace_back(k.t_s, static_cast<int>(c));
        }
        state = k.clamp;
      }
    }
    std::sort(ons.begin(), ons.end());
    for (std::size_t i = 0; i < ons.size(); ++i) {
      for (std::size_t j = i + 1; j < ons.size() && ons[j].first - ons[i].first < st - kTolT; ++j) {
        const double dt = ons[j].first - ons[i].first;
        if (dt > kTolT && ons[j].second != ons[i].second) {
          add("stagger", ons[j].second, "", ons[j].first,
              "clamps on " + f(dt) + " s after \"" + id(ons[i].second) + "\" (at " + f(ons[i].first) +
                  " s); clamp-ons of different CAFEs must be " + f(st) + " s apart (or simultaneous)");
        }
      }
    }
  }

  /// The CAFE stands still at `x` over [a, b] (checked at a, b and every breakpoint in between).
  bool still_at(int c, double a, double b, double x, double* bad_t, double* bad_x) const {
    std::vector<double> times = motion_[c].inside(a, b);
    times.push_back(a);
    times.push_back(b);
    for (double t : times) {
      const double y = motion_[c].at(t);
      if (std::abs(y - x) > kTolX) {
        *bad_t = t, *bad_x = y;
        return false;
      }
    }
    return true;
  }

  void check_dwell(int c, const TaskSpec& ts, const ScheduledTask& e, double want_x, const std::string& what) {
    if (std::abs(e.position_m - want_x) > kTolX) {
      add("position", c, ts.id, e.start_s,
          what + "entry says " + f(e.position_m) + " m, the task needs this member at " + f(want_x) + " m");
    }
    double bt = 0, bx = 0;
    if (!still_at(c, e.start_s, e.end_s, want_x, &bt, &bx)) {
      add("stationary", c, ts.id, bt,
          what + "the CAFE is at " + f(bx) + " m at " + f(bt) + " s, not standing still at " + f(want_x) +
              " m through [" + f(e.start_s) + ", " + f(e.end_s) + "] s");
    }
  }

  void check_tasks() {
    std::map<std::string, std::pair<double, double>> span;  // task → (start, end) as scheduled
    for (const auto& [task, es] : entries_) {
      if (task_index(task) < 0) {
        add("task-unknown", es.front().cafe, task, es.front().e->start_s,
            "the schedule has task \"" + task + "\", which the scenario does not");
      }
      double a = std::numeric_limits<double>::infinity(), b = -a;
      for (const Entry& e : es) a = std::min(a, e.e->start_s), b = std::max(b, e.e->end_s);
      span[task] = {a, b};
    }
    for (std::size_t ti = 0; ti < sc_.tasks.size(); ++ti) {
      const TaskSpec& ts = sc_.tasks[ti];
      const auto it = entries_.find(ts.id);
      if (it == entries_.end()) {
        add("task-missing", -1, ts.id, 0, "task \"" + ts.id + "\" is not in the schedule");
        continue;
      }
      check_task(ts, it->second);
      const auto [start, end] = span[ts.id];
      if (start < ts.release_s - kTolT) {
        add("release", -1, ts.id, start,
            "starts at " + f(start) + " s, before its release time " + f(ts.release_s) + " s");
      }
      if (ts.due_s && end > *ts.due_s + kTolT) {
        add("due", -1, ts.id, end, "ends at " + f(end) + " s, after its due time " + f(*ts.due_s) + " s");
      }
      for (int j : ts.after) {
        const auto pj = span.find(sc_.tasks[j].id);
        if (pj == span.end()) continue;
        if (start < pj->second.second - kTolT) {
          add("precedence", -1, ts.id, start,
              "starts at " + f(start) + " s, before \"" + sc_.tasks[j].id + "\" ends at " + f(pj->second.second) +
                  " s");
        }
      }
    }
  }

  void check_task(const TaskSpec& ts, const std::vector<Entry>& es) {
    // members and their entries
    std::map<int, std::vector<const ScheduledTask*>> by_cafe;
    for (const Entry& e : es) by_cafe[e.cafe].push_back(e.e);
    std::vector<int> members;
    for (const auto& [c, list] : by_cafe) members.push_back(c);  // sorted left to right
    const double t0 = es.front().e->start_s;
    std::string names;
    for (int c : members) names += (names.empty() ? "\"" : ", \"") + id(c) + "\"";
    if (static_cast<int>(members.size()) != ts.crew) {
      add("crew", -1, ts.id, t0,
          "done by " + std::to_string(members.size()) + " CAFE(s) (" + names + "), the task needs " +
              std::to_string(ts.crew));
      return;
    }
    if (!ts.cafes.empty() && members != ts.cafes) {
      std::string want;
      for (int c : ts.cafes) want += (want.empty() ? "\"" : ", \"") + id(c) + "\"";
      add("crew", -1, ts.id, t0, "done by " + names + ", the task names " + want);
      return;
    }
    for (std::size_t m = 1; m < members.size(); ++m) {
      if (members[m] != members[m - 1] + 1) {
        add("crew", -1, ts.id, t0, "the crew " + names + " are not neighbours on the line");
        return;
      }
    }
    // the right entries per member
    const ScheduledTask* first = nullptr;  // reference member's visit/mirror entry or pick
    const ScheduledTask* first_place = nullptr;
    for (int c : members) {
      const auto& list = by_cafe[c];
      const ScheduledTask* main = nullptr;
      const ScheduledTask* place = nullptr;
      bool bad = false;
      for (const ScheduledTask* e : list) {
        if (ts.kind == TaskKind::carry) {
          const ScheduledTask*& slot = e->phase == "pick" ? main : e->phase == "place" ? place : main;
          if (e->phase.empty() || slot) bad = true;
          slot = e;
        } else {
          if (!e->phase.empty() || main) bad = true;
          main = e;
        }
      }
      if (bad || !main || (ts.kind == TaskKind::carry && !place)) {
        add("task-once", c, ts.id, list.front()->start_s,
            ts.kind == TaskKind::carry ? "a carry task needs exactly one \"pick\" and one \"place\" entry per member"
                                       : "the task must appear exactly once per member, without a phase");
        return;
      }
      for (const ScheduledTask* e : list) {
        if (e->end_s < e->start_s - kTolT) {
          add("duration", c, ts.id, e->start_s, "ends (" + f(e->end_s) + " s) before it starts (" + f(e->start_s) +
                                                    " s)");
          return;
        }
        if (e->start_s < sc_.cafes[c].ready_s - kTolT) {
          add("ready", c, ts.id, e->start_s,
              "starts at " + f(e->start_s) + " s, before the CAFE is ready at " + f(sc_.cafes[c].ready_s) + " s");
        }
      }
      if (!first) {
        first = main, first_place = place;
      } else {
        bool same = std::abs(main->start_s - first->start_s) <= kTolT && std::abs(main->end_s - first->end_s) <= kTolT;
        if (place) {
          same = same && std::abs(place->start_s - first_place->start_s) <= kTolT &&
                 std::abs(place->end_s - first_place->end_s) <= kTolT;
        }
        if (!same) {
          add("crew-sync", c, ts.id, main->start_s,
              "member \"" + id(c) + "\" works [" + f(main->start_s) + ", " + f(main->end_s) + "] s, member \"" +
                  id(members.front()) + "\" [" + f(first->start_s) + ", " + f(first->end_s) +
                  "] s: a crew works together");
        }
      }
    }
    const int k = ts.crew;
    for (int m = 0; m < k; ++m) {
      const int c = members[m];
      const ScheduledTask* main = nullptr;
      const ScheduledTask* place = nullptr;
      for (const ScheduledTask* e : by_cafe[c]) (e->phase == "place" ? place : main) = e;
      switch (ts.kind) {
        case TaskKind::visit:
          if (main->end_s - main->start_s < ts.duration_s - kTolT) {
            add("duration", c, ts.id, main->start_s,
                "dwells " + f(main->end_s - main->start_s) + " s, the task takes " + f(ts.duration_s) + " s");
          }
          check_dwell(c, ts, *main, ts.position_m + Scenario::member_offset_m(m, k, ts.separation_m), "");
          break;
        case TaskKind::carry:
          if (main->end_s - main->start_s < ts.duration_s - kTolT) {
            add("duration", c, ts.id, main->start_s,
                "picks for " + f(main->end_s - main->start_s) + " s, the pick takes " + f(ts.duration_s) + " s");
          }
          if (place->end_s - place->start_s < ts.place_duration_s - kTolT) {
            add("duration", c, ts.id, place->start_s,
                "places for " + f(place->end_s - place->start_s) + " s, the place takes " +
                    f(ts.place_duration_s) + " s");
          }
          if (place->start_s < main->end_s - kTolT) {
            add("duration", c, ts.id, place->start_s,
                "the place starts (" + f(place->start_s) + " s) before the pick ends (" + f(main->end_s) + " s)");
          }
          check_dwell(c, ts, *main, ts.position_m + Scenario::member_offset_m(m, k, ts.separation_m), "pick: ");
          check_dwell(c, ts, *place, ts.to_m + Scenario::member_offset_m(m, k, ts.separation_m), "place: ");
          break;
        case TaskKind::mirror: {
          const double a = ts.position_m + Scenario::member_offset_m(m, 2, ts.from_separation_m);
          const double b = ts.position_m + Scenario::member_offset_m(m, 2, ts.to_separation_m);
          const double xa = motion_[c].at(main->start_s), xb = motion_[c].at(main->end_s);
          if (std::abs(xa - a) > kTolX || std::abs(main->position_m - a) > kTolX) {
            add("position", c, ts.id, main->start_s,
                "starts the mirror move at " + f(xa) + " m (entry: " + f(main->position_m) + " m), it needs " + f(a) +
                    " m");
          }
          if (std::abs(xb - b) > kTolX || std::abs(main->end_position_m - b) > kTolX) {
            add("position", c, ts.id, main->end_s,
                "ends the mirror move at " + f(xb) + " m (entry: " + f(main->end_position_m) + " m), it needs " +
                    f(b) + " m");
          }
          break;
        }
      }
    }
    if (ts.kind == TaskKind::mirror) check_mirror(ts, members[0], members[1], *first);
    if (ts.kind == TaskKind::carry && k >= 2) check_carry(ts, members, first->start_s, first_place->end_s);
  }

  void check_mirror(const TaskSpec& ts, int l, int r, const ScheduledTask& e) {
    std::vector<double> times = motion_[l].inside(e.start_s, e.end_s);
    const auto more = motion_[r].inside(e.start_s, e.end_s);
    times.insert(times.end(), more.begin(), more.end());
    times.push_back(e.start_s);
    times.push_back(e.end_s);
    std::sort(times.begin(), times.end());
    for (double t : times) {
      const double mid = 0.5 * (motion_[l].at(t) + motion_[r].at(t));
      if (std::abs(mid - ts.position_m) > kTolX) {
        add("mirror", l, ts.id, t,
            "\"" + id(l) + "\" at " + f(motion_[l].at(t)) + " m and \"" + id(r) + "\" at " + f(motion_[r].at(t)) +
                " m are not symmetric about " + f(ts.position_m) + " m at " + f(t) + " s");
        return;
      }
    }
  }

  void check_carry(const TaskSpec& ts, const std::vector<int>& members, double a, double b) {
    // identical commands (times and clamps) whose effect falls inside the carry
    auto inside = [&](int c) {
      std::vector<ClampCommand> out;
      for (const ClampCommand& k : cmds_[c]) {
        const double eff = k.t_s + delay();
        if (eff > a + kTolT && eff < b - kTolT) out.push_back(k);
      }
      return out;
    };
    const auto ref = inside(members.front());
    for (std::size_t m = 1; m < members.size(); ++m) {
      const auto mine = inside(members[m]);
      bool same = mine.size() == ref.size();
      for (std::size_t i = 0; same && i < ref.size(); ++i) {
        same = std::abs(mine[i].t_s - ref[i].t_s) <= kTolT && mine[i].clamp == ref[i].clamp;
      }
      if (!same) {
        add("carry-sync", members[m], ts.id, a,
            "\"" + id(members[m]) + "\" has " + std::to_string(mine.size()) + " command(s) during the carry, \"" +
                id(members.front()) + "\" " + std::to_string(ref.size()) +
                ": carry members must switch at the same instants");
      }
      // constant offsets through the whole carry
      std::vector<double> times = motion_[members[m]].inside(a, b);
      const auto more = motion_[members.front()].inside(a, b);
      times.insert(times.end(), more.begin(), more.end());
      times.push_back(a);
      times.push_back(b);
      std::sort(times.begin(), times.end());
      const double want = (static_cast<double>(m)) * ts.separation_m;
      for (double t : times) {
        const double d = motion_[members[m]].at(t) - motion_[members.front()].at(t);
        if (std::abs(d - want) > kTolX) {
          add("carry-sync", members[m], ts.id, t,
              "\"" + id(members[m]) + "\" is " + f(d) + " m from \"" + id(members.front()) + "\" at " + f(t) +
                  " s; during the carry it must stay " + f(want) + " m away");
          break;
        }
      }
    }
  }

  void check_one_at_a_time() {
    for (std::size_t c = 0; c < sched_.size(); ++c) {
      if (!sched_[c]) continue;
      std::vector<const ScheduledTask*> es;
      for (const ScheduledTask& e : sched_[c]->tasks) es.push_back(&e);
      std::stable_sort(es.begin(), es.end(),
                       [](const ScheduledTask* x, const ScheduledTask* y) { return x->start_s < y->start_s; });
      for (std::size_t i = 1; i < es.size(); ++i) {
        if (es[i]->start_s < es[i - 1]->end_s - kTolT && es[i]->task != es[i - 1]->task) {
          add("one-at-a-time", static_cast<int>(c), es[i]->task, es[i]->start_s,
              "starts \"" + es[i]->task + "\" at " + f(es[i]->start_s) + " s while \"" + es[i - 1]->task +
                  "\" runs until " + f(es[i - 1]->end_s) + " s");
        }
      }
    }
  }

  void check_makespan() {
    double last = 0;
    for (const auto& [task, es] : entries_) {
      for (const Entry& e : es) last = std::max(last, e.e->end_s);
    }
    if (std::abs(s_.makespan_s - last) > kTolT) {
      add("makespan", -1, "", s_.makespan_s,
          "makespan_s is " + f(s_.makespan_s) + " s, the last task ends at " + f(last) + " s");
    }
    if (s_.lower_bound_s > s_.makespan_s + kTolT) {
      add("lower-bound", -1, "", s_.makespan_s,
          "lower_bound_s " + f(s_.lower_bound_s) + " s exceeds the makespan " + f(s_.makespan_s) + " s");
    }
    if (s_.status == "optimal" && s_.lower_bound_s < s_.makespan_s - kTolT) {
      add("status", -1, "", s_.makespan_s,
          "status \"optimal\" but the lower bound " + f(s_.lower_bound_s) + " s does not reach the makespan " +
              f(s_.makespan_s) + " s");
    }
    if (!s_.status.empty() && s_.status != "optimal" && s_.status != "feasible") {
      add("status", -1, "", 0, "status \"" + s_.status + "\": a schedule is \"optimal\" or \"feasible\"");
    }
  }

  void check_sag() {
    const std::size_t n = sc_.cafes.size();
    const std::vector<PayloadHold> holds = payload_holds(sc_, s_);
    struct Check {
      int cafe;
      const ScheduledTask* e;
      double want;         // the sag model's value
      bool failed;         // the model fails there:
      std::string reason;  // why
    };
    std::vector<Check> checks;
    for (std::size_t c = 0; c < sched_.size(); ++c) {
      if (!sched_[c]) continue;
      for (const ScheduledTask& e : sched_[c]->tasks) {
        if (std::isfinite(e.sag_m)) checks.push_back({static_cast<int>(c), &e, 0.0, false, {}});
      }
    }
    // one solve of the sag model per entry, each on its own (the threads share nothing they
    // write), in time order: the positions by walking along the motions
    std::vector<std::size_t> by_time(checks.size());
    for (std::size_t i = 0; i < by_time.size(); ++i) by_time[i] = i;
    std::stable_sort(by_time.begin(), by_time.end(),
                     [&](std::size_t a, std::size_t b) { return checks[a].e->start_s < checks[b].e->start_s; });
    constexpr std::size_t kChunk = 64;
    parallel_for((checks.size() + kChunk - 1) / kChunk, 0, [&](std::size_t chunk) {
      std::vector<double> pos(n);
      std::vector<Motion::Cursor> at(motion_.begin(), motion_.end());
      for (std::size_t i = chunk * kChunk; i < std::min(checks.size(), (chunk + 1) * kChunk); ++i) {
        Check& k = checks[by_time[i]];
        const double t = k.e->start_s;
        for (std::size_t j = 0; j < n; ++j) pos[j] = at[j].at(t);
        try {
          k.want = static_sag_of(sc_, pos, payloads_at(holds, n, t), k.cafe);
        } catch (const std::exception& ex) {
          k.failed = true;
          k.reason = ex.what();
        }
      }
    });
    for (const Check& k : checks) {
      const ScheduledTask& e = *k.e;
      if (k.failed) {
        add("sag", k.cafe, e.task, e.start_s, "the sag model fails there: " + k.reason);
      } else if (std::abs(k.want - e.sag_m) > std::max(1e-6, 1e-3 * std::abs(k.want))) {
        add("sag", k.cafe, e.task, e.start_s,
            "sag_m is " + f(e.sag_m) + " m, the rig's sag model gives " + f(k.want) + " m there");
      }
    }
  }
};

}  // namespace

std::vector<Violation> verify_schedule(const Scenario& scenario, const Schedule& schedule) {
  return Verifier(scenario, schedule).run();
}

nlohmann::json verification_to_json(const Scenario& sc, const std::vector<Violation>& vs) {
  nlohmann::json list = nlohmann::json::array();
  for (const Violation& v : vs) {
    list.push_back({{"rule", v.rule}, {"cafe", v.cafe}, {"task", v.task}, {"t_s", v.t_s}, {"message", v.message}});
  }
  return {{"format", "cafes.verification/1"}, {"generator", generator()}, {"scenario", sc.name}, {"valid", vs.empty()}, {"violations", list}};
}

}  // namespace cafes
