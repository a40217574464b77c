#include "cafes/control/executive.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "cafes/control/replan.hpp"
#include "cafes/control/rig_clock.hpp"
#include "cafes/control/transport.hpp"
#include "cafes/core/error.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/verify.hpp"

namespace cafes::control {

namespace {

using nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Lock-step re-plans stop at ExecutiveOptions::replan_effort; this wall-clock limit only
/// guards against a machine so slow that the work limit would take minutes.
constexpr double kLockstepPlanLimit_s = 120;
/// The planner's share of a real-time re-plan's budget (the rest: schedule, verification).
constexpr double kPlanShare = 0.8;

struct Cmd {
  std::string id;
  ClampState clamp;
  double effect_s;        ///< intended effect (planned + shifts; re-timed for clamp-offs)
  double stop_at_m = NAN; ///< clamp-off: the planned stop position
  int group = -1;         ///< carry: commands of all members that must switch together
  bool correction = false;  ///< a move to the place of the task it waits for (not in the plan)
  bool sent = false;
  double sent_effect_s = NAN;  ///< as sent (the rig's effect comes the measured lag later)
  double sent_lag_s = 0;       ///< clamp-off: the lag it was sent ahead by
  bool on_time = true;         ///< clamp-off: sent for its predicted instant (not the earliest the link allowed)
};

struct Entry {              ///< one member's part of one phase of one task
  int task = -1;            ///< Scenario::tasks index (of the scenario being run)
  std::string task_id;
  std::string phase;        ///< "" | "pick" | "place"
  bool dwell = true;        ///< standing still through it (visit, pick, place); mirror: a move
  bool emits_start = true, emits_end = true;  ///< carry: start at the pick, end at the place
  double start_s = 0, end_s = 0;   ///< planned (shifted) times
  double position_m = 0;
  bool started = false, ended = false;
  double actual_start_s = 0;
  int corrections = 0;      ///< moves sent to bring the CAFE to its place
};

struct Cafe {
  std::string id;
  double length_m = 0;
  // measured
  double t = -1, x = 0;
  ClampReport clamp = ClampReport::stationary;
  double factor = 1;        ///< measured speed / planned speed (median of the recent samples)
  int factor_samples = 0;
  std::vector<double> recent;  ///< last speed ratios while moving (ring)
  bool lost = false;
  // plan
  std::vector<Cmd> cmds;    ///< remaining, by effect time
  std::vector<Entry> tasks; ///< remaining, by start
  double last_issue_s = -kInf;
  double last_cam_start_s = -kInf;  ///< cam start the last sent command asked for
  ClampState last_clamp = ClampState::stationary;  ///< after the last sent command
  double hold_since_s = kInf;
  // the last clamp-off whose cam has started, until the CAFE has stopped: where it was to stop
  double stop_target_m = NAN;
  int stop_dir = 0;
  double stop_lag_s = 0;
  ClampReport steady = ClampReport::stationary;  ///< the last report that was not "switching"
  double rest_m = NAN;      ///< where the last "stationary" report put it
  // the last clamp-on from rest whose cam has started, until its motion is measured: where
  // the CAFE stood, and the moving samples seen since
  double start_rest_m = NAN;
  int start_dir = 0;
  int start_samples = 0;
};

class Executive {
 public:
  Executive(const Scenario& sc, const Schedule& sch, Transport& tr, const ExecutiveOptions& o,
            const std::function<void(const json&)>& log)
      : sc_(sc), tr_(tr), o_(o), log_(log) {
    speed_ = sch.speed_mps > 0 ? sch.speed_mps : sc.rig.drive.speed_mps;
    delay_ = sc.rig.clamp.engage_delay_s;
    switch_ = sc.rig.clamp.switch_time_s;
    for (const CafeSpec& c : sc.cafes) {
      Cafe k;
      k.id = c.id;
      k.length_m = c.length_m;
      k.x = c.position_m;
      cafes_.push_back(k);
    }
    done_.assign(sc.tasks.size(), false);
    load(sc_, sch, o_.lead_s);  // rig time lead_s is the schedule's time 0
    report_.tasks = static_cast<int>(sc.tasks.size());
    const double makespan = sch.makespan_s;
    max_duration_ = o.max_duration_s > 0 ? o.max_duration_s : 3 * makespan + 120;
  }

  ExecutiveReport run() {
    bool connected = true;
    try {
      wait_hello();
      tr_.send(Start{});
      for (;;) {
        if (lockstep_) {
          now_ = await_tick();
        } else {
          pump(0.5 / (rate_ * scale_));
          if (!std::isfinite(clock_.seen())) continue;
          now_ = std::max(now_, clock_.now(wall()));
        }
        if (now_ > max_duration_) {
          report_.reason = "the run lasted longer than " + std::to_string(max_duration_) + " s";
          break;
        }
        if (!o_.open_loop) detect_lost();
        if (!report_.stopped && o_.terminate && o_.terminate()) halt();
        if (report_.stopped) {
          if (standing() || now_ > stops_effective_s() + o_.lost_after_s + 2.0 / rate_) break;
        } else if (stopping_) {
          if (ready_to_replan()) {
            if (!replan()) break;
          }
        } else {
          for (std::size_t i = 0; i < cafes_.size(); ++i) drive(static_cast<int>(i));
        }
        if (!report_.stopped) tasks_step();
        if (finished()) break;
        if (lockstep_) {
          tr_.send(Ack{now_, sent_});
          sent_ = 0;
        }
      }
    } catch (const TransportClosed& e) {
      // the rig is gone (or never answered): the run ends here, not complete
      connected = false;
      report_.reason = std::string("the rig's connection ended: ") + e.what();
    }
    if (connected) tr_.send(End{});
    report_.duration_s = now_;
    report_.tasks_done = done_before_ + static_cast<int>(std::count(done_.begin(), done_.end(), true));
    report_.complete = report_.tasks_done == report_.tasks;
    if (report_.complete) report_.reason.clear();
    if (!report_.complete && report_.reason.empty() && abandoned_ > 0) {
      report_.reason = std::to_string(abandoned_) + " task(s) abandoned: no CAFE that still answers can reach them";
    }
    for (const Cafe& c : cafes_) {
      if (c.lost) report_.lost.push_back(c.id);
    }
    return report_;
  }

 private:
  // ---- messages
  void wait_hello() {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(o_.start_timeout_s);
    for (;;) {
      const double left = std::chrono::duration<double>(until - std::chrono::steady_clock::now()).count();
      if (left <= 0) throw TransportClosed("no hello from the rig within " + std::to_string(o_.start_timeout_s) + " s");
      const auto m = tr_.receive(left);
      if (!m) continue;
      if (const auto* h = std::get_if<Hello>(&*m)) {
        // lock-step: rig time is the only clock (the wall clock of this process is never read)
        lockstep_ = h->lockstep;
        scale_ = lockstep_ ? 1.0 : h->time_scale;
        rate_ = h->telemetry_rate_hz;
        clock_ = RigClock(scale_);
        for (const Cafe& c : cafes_) {
          if (std::find(h->cafes.begin(), h->cafes.end(), c.id) == h->cafes.end()) {
            throw InputError("hello", "the rig has no CAFE \"" + c.id + "\" of the scenario");
          }
        }
        return;
      }
    }
  }

  /// Reads every message that has arrived, waiting up to `wall_s` for the first (real time).
  void pump(double wall_s) {
    for (auto m = tr_.receive(wall_s); m; m = tr_.receive(0)) handle(*m);
  }

  /// Lock-step: reads up to the rig's next tick and every message it counts; its time.
  double await_tick() {
    constexpr double kTimeout_s = 300;
    long long received = 0;
    std::optional<Tick> tick;
    while (!tick || received < tick->messages) {
      const auto m = tr_.receive(kTimeout_s);
      if (!m) throw TransportClosed("no tick from the rig within " + std::to_string(kTimeout_s) + " s");
      if (const auto* t = std::get_if<Tick>(&*m)) {
        tick = *t;
        continue;
      }
      ++received;
      handle(*m);
    }
    clock_.observe(tick->t_s, tick->t_s);
    return tick->t_s;
  }

  void handle(const Message& m) {
    if (const auto* t = std::get_if<Telemetry>(&m)) {
      const int i = index_of(t->cafe);
      clock_.observe(t->t_s, lockstep_ ? t->t_s : wall());
      if (i >= 0) measure(cafes_[i], *t);
    } else if (const auto* f = std::get_if<Fault>(&m)) {
      // a late command's cam started when the fault says: the switch time counts from then
      const int i = index_of(f->cafe);
      // (and the link is slower than the margin: widen it)
      if (i >= 0 && f->code == "late-command") {
        cafes_[i].last_issue_s = std::max(cafes_[i].last_issue_s, f->t_s);
        clock_.observe_late_command(f->t_s - cafes_[i].last_cam_start_s);
      }
      log_(to_json(*f));
    }
  }

  /// Every message to the rig after start (counted for the lock-step ack).
  void send(const Message& m) {
    tr_.send(m);
    ++sent_;
  }

  /// One measurement of the clamp lag, s: the median of the last few is the lag.
  void learn_lag(double lag) {
    constexpr std::size_t kLags = 9;
    if (lags_.size() == kLags) lags_.erase(lags_.begin());
    lags_.push_back(lag);
    std::vector<double> sorted = lags_;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    lag_s_ = sorted[sorted.size() / 2];
    report_.clamp_lag_s = lag_s_;
  }

  void measure(Cafe& c, const Telemetry& t) {
    if (!std::isnan(c.stop_target_m) && t.clamp == ClampReport::stationary) {
      // how much later than asked the clamp-off took effect: the overshoot at the measured
      // speed (only when it was seen moving up to now: a CAFE whose clamp-on was refused
      // never moved and says nothing about the lag)
      if (c.clamp != ClampReport::stationary) learn_lag(c.stop_lag_s + c.stop_dir * (t.x_m - c.stop_target_m) / speed_of(c));
      c.stop_target_m = NAN;
    }
    update_speed(c, t);
    if (!std::isnan(c.start_rest_m)) {
      // how much later than asked the clamp-on took effect: when the motion began, from the
      // distance covered since at the measured speed, at the 5th moving sample (the speed
      // measured on this motion); the first measurement of a run at the first moving sample,
      // so that short first moves are timed with it
      const int samples = lags_.empty() ? 1 : 5;
      if (t.clamp == (c.start_dir > 0 ? ClampReport::upper : ClampReport::lower)) {
        if (++c.start_samples >= samples) {
          const double began = t.t_s - c.start_dir * (t.x_m - c.start_rest_m) / speed_of(c);
          learn_lag(began - (c.last_issue_s + delay_));
          c.start_rest_m = NAN;
        }
      } else if (c.start_samples > 0) {
        c.start_rest_m = NAN;  // stopped before: no measurement
      }
    }
    c.t = t.t_s;
    c.x = t.x_m;
    c.clamp = t.clamp;
    if (t.clamp != ClampReport::switching) c.steady = t.clamp;
    if (t.clamp == ClampReport::stationary) c.rest_m = t.x_m;
  }

  void update_speed(Cafe& c, const Telemetry& t) {
    if (c.t >= 0 && t.t_s > c.t && t.clamp == c.clamp && (t.clamp == ClampReport::upper || t.clamp == ClampReport::lower)) {
      // the median of the recent ratios: a knot jump or a noise spike is not the speed
      const double f = std::abs(t.x_m - c.x) / ((t.t_s - c.t) * speed_);
      constexpr std::size_t kWindow = 51;
      if (c.recent.size() < kWindow) {
        c.recent.push_back(f);
      } else {
        c.recent[c.factor_samples % kWindow] = f;
      }
      ++c.factor_samples;
      std::vector<double> sorted = c.recent;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      c.factor = sorted[sorted.size() / 2];
    }
  }

  int index_of(const std::string& id) const {
    for (std::size_t i = 0; i < cafes_.size(); ++i) {
      if (cafes_[i].id == id) return static_cast<int>(i);
    }
    return -1;
  }

  void send_clamp(Cafe& c, Cmd& cmd, double effect) {
    ClampMessage m{cmd.id, c.id, cmd.clamp, std::max(0.0, effect)};
    send(m);
    json j = to_json(m);
    j["sent_s"] = now_;
    log_(j);
    if (cmd.sent) ++report_.retimings;
    ++report_.commands_sent;
    cmd.sent = true;
    cmd.sent_effect_s = m.effect_s;
    c.last_cam_start_s = m.effect_s - delay_;
  }

  /// Local monotonic time, s.
  double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(); }
  /// How long before its cam start a command must be sent to arrive in time, rig s: three
  /// telemetry periods plus the lateness of the recent late commands.
  double margin_s() const { return 3.0 / rate_ + clock_.command_lateness_s(); }

  // ---- commands
  double speed_of(const Cafe& c) const { return speed_ * c.factor; }

  /// When the last committed command's effect is measured to begin: its cam start + the
  /// engage delay + the clamp lag learned from telemetry, rig s.
  double last_effect_s(const Cafe& c) const { return c.last_issue_s + delay_ + lag_s_; }

  /// Effect time at which CAFE c, moving on the clamp it last committed to, reaches
  /// `stop_at`: from its measured state, or, before telemetry shows the motion, from where it
  /// stood when the clamp-on took effect (its cam start, late or not, + the engage delay).
  /// NaN when it is not moving or the telemetry still shows an earlier motion.
  double predicted_stop(const Cafe& c, double stop_at) const {
    const int dir = direction(c.last_clamp);
    if (dir == 0) return NAN;
    const double moving_from = last_effect_s(c);
    // (telemetry stamped at the instant the motion began shows it)
    if (c.t < moving_from - 1e-6 && (c.clamp == ClampReport::upper || c.clamp == ClampReport::lower)) return NAN;
    return std::max(c.t, moving_from) + (stop_at - c.x) / (dir * speed_of(c));
  }

  void drive(int i) {
    Cafe& c = cafes_[i];
    if (c.lost || c.cmds.empty()) return;
    Cmd& cmd = c.cmds.front();
    // committed once its cam has started
    if (cmd.sent && now_ >= cmd.sent_effect_s - delay_) {
      c.last_issue_s = cmd.sent_effect_s - delay_;
      c.start_rest_m = NAN;
      if (!o_.open_loop && cmd.clamp != ClampState::stationary && c.last_clamp == ClampState::stationary &&
          c.steady == ClampReport::stationary && !std::isnan(c.rest_m)) {
        c.start_rest_m = c.rest_m;
        c.start_dir = direction(cmd.clamp);
        c.start_samples = 0;
      }
      if (!o_.open_loop && cmd.clamp == ClampState::stationary && !std::isnan(cmd.stop_at_m) && cmd.group < 0 &&
          cmd.on_time && c.last_clamp != ClampState::stationary) {
        c.stop_target_m = cmd.stop_at_m;
        c.stop_dir = direction(c.last_clamp);
        c.stop_lag_s = cmd.sent_lag_s;
      }
      c.last_clamp = cmd.clamp;
      c.cmds.erase(c.cmds.begin());
      return;
    }
    const double earliest = c.last_issue_s + switch_ + delay_;  // the cam's own limit
    if (o_.open_loop) {
      if (!cmd.sent && now_ >= cmd.effect_s - delay_ - o_.lead_s) send_clamp(c, cmd, cmd.effect_s);
      return;
    }
    const bool clamp_off = cmd.clamp == ClampState::stationary && !std::isnan(cmd.stop_at_m) &&
                           c.last_clamp != ClampState::stationary;
    if (clamp_off) {
      // the CAFE stops where it was planned to, when it gets there: sent a lead ahead of the
      // predicted instant (a CAFE faster than planned gets there before the planned one)
      double t_eff = cmd.effect_s;
      double sum = 0;
      int n = 0;
      for (const Cafe& d : cafes_) {
        for (const Cmd& e : d.cmds) {
          if (&e == &cmd || (cmd.group >= 0 && e.group == cmd.group)) {
            const double at = predicted_stop(d, e.stop_at_m);
            if (std::isfinite(at)) sum += at, ++n;
          }
        }
      }
      if (n > 0) t_eff = sum / n;
      if (now_ < std::min(cmd.effect_s, t_eff) - lag_s_ - delay_ - o_.lead_s) return;
      // sent the measured lag ahead of the instant it should take effect, as early as the cam
      // and the link allow
      const double send_at = std::max({t_eff - lag_s_, earliest, now_ + delay_ + margin_s()});
      // send, or re-time while the cam has not started (half a telemetry period of margin)
      if (!cmd.sent || (std::abs(send_at - cmd.sent_effect_s) > 2e-3 && now_ < cmd.sent_effect_s - delay_ - margin_s() - 2.0 / rate_)) {
        cmd.on_time = send_at <= t_eff - lag_s_ + 1e-9;
        cmd.sent_lag_s = lag_s_;
        send_clamp(c, cmd, send_at);
      }
      return;
    }
    // a clamp-on (or a reversal's second half): wait for the task, the cam and the guard;
    // the members of a carry or a mirror start together (one instant, one guard check)
    if (cmd.sent) return;
    std::vector<Member> members{{i, &cmd}};
    if (cmd.group >= 0 && !group_at_front(cmd.group, members)) return;
    double t_eff = -kInf;
    for (const auto& [j, k] : members) {
      const std::optional<double> at = clamp_on_time(cafes_[j], *k);
      if (!at) return;
      t_eff = std::max(t_eff, *at);
    }
    if (!guard(members, t_eff)) {
      bool fresh = false;
      for (const auto& [j, k] : members) {
        Cafe& d = cafes_[j];
        if (d.hold_since_s == kInf) d.hold_since_s = now_, fresh = true;
        const double shift = now_ + o_.lead_s + delay_ - k->effect_s;
        if (shift > 0) shift_cafe(d, shift);
        if (now_ - d.hold_since_s > o_.hold_limit_s) start_replan("command " + k->id + " of " + d.id + " held by the guard");
      }
      report_.holds += fresh;
      return;
    }
    for (const auto& [j, k] : members) {
      Cafe& d = cafes_[j];
      d.hold_since_s = kInf;
      // shift the rest of this CAFE's plan by the delay this command takes
      if (t_eff > k->effect_s + 1e-9) shift_cafe(d, t_eff - k->effect_s);
      send_clamp(d, *k, t_eff);
    }
  }

  using Member = std::pair<int, Cmd*>;
  /// The commands of `group`, when each is the next one of its CAFE (false: a member is not there yet).
  bool group_at_front(int group, std::vector<Member>& members) {
    members.clear();
    for (std::size_t j = 0; j < cafes_.size(); ++j) {
      Cafe& d = cafes_[j];
      for (std::size_t k = 0; k < d.cmds.size(); ++k) {
        if (d.cmds[k].group != group) continue;
        if (k > 0 || d.lost) return false;
        members.emplace_back(static_cast<int>(j), &d.cmds[k]);
      }
    }
    return true;
  }

  /// The earliest effect time of the clamp-on `cmd` at the front of c's commands, or nullopt
  /// while a task comes first or it is not yet time to send it.
  std::optional<double> clamp_on_time(const Cafe& c, const Cmd& cmd) const {
    for (const Entry& e : c.tasks) {
      if (e.started && !e.ended && e.dwell && e.actual_start_s + (e.end_s - e.start_s) > cmd.effect_s + 1e-9) return std::nullopt;  // busy
      if (!e.started && !cmd.correction && e.start_s < cmd.effect_s - 1e-9) return std::nullopt;  // a task comes first
    }
    const double t_eff = std::max(cmd.effect_s, c.last_issue_s + switch_ + delay_);  // the cam's own limit
    if (now_ < t_eff - delay_ - o_.lead_s) return std::nullopt;
    return std::max(t_eff, now_ + delay_ + margin_s());
  }

  void shift_cafe(Cafe& c, double by) {
    for (Cmd& k : c.cmds) {
      if (!k.sent) k.effect_s += by;
    }
    for (Entry& e : c.tasks) {
      if (!e.started) e.start_s += by, e.end_s += by;
    }
  }

  // ---- the guard: predicted motion of every CAFE from its measured state
  struct Path {
    std::vector<double> t, x;
    std::vector<int> v;  // sign on each segment after t[k]
  };

  /// CAFE i's motion from its measured state as far as it is committed: the commands sent
  /// (and `extra` at `extra_effect`, the one the guard checks), each motion running on to
  /// its clamp-off's stop position however far that is. An unsent clamp-on is not assumed:
  /// it is checked when its turn comes, and until then the CAFE stays where it stops (so a
  /// CAFE that is late to leave, or held, is never run into). `horizon` ends a motion whose
  /// stop is not known.
  Path predict(int i, const Cmd* extra, double extra_effect, double horizon) const {
    const Cafe& c = cafes_[i];
    Path p;
    int dir = c.clamp == ClampReport::upper ? 1 : c.clamp == ClampReport::lower ? -1 : direction(c.last_clamp);
    if (c.clamp == ClampReport::switching) dir = 0;
    double t = now_, x = c.x + dir * speed_of(c) * std::max(0.0, now_ - c.t);
    if (c.lost) dir = 0;
    p.t.push_back(t), p.x.push_back(x), p.v.push_back(dir);
    std::vector<std::pair<double, const Cmd*>> cmds;
    if (!c.lost) {
      for (const Cmd& k : c.cmds) {
        if (&k == extra) continue;
        cmds.emplace_back(k.sent ? k.sent_effect_s + lag_s_ : k.effect_s, &k);
      }
      if (extra) cmds.emplace_back(extra_effect, extra);
    }
    std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    double stop_at = NAN;
    if (dir != 0) {
      for (const auto& [te, k] : cmds) {
        if (k->clamp == ClampState::stationary) {
          stop_at = k->stop_at_m;
          break;
        }
      }
    }
    for (const auto& [te, k] : cmds) {
      if (!k->sent && k != extra && k->clamp != ClampState::stationary) break;
      // moving toward a clamp-off's position stops there, sooner or later than planned (the
      // closed loop re-times the clamp-off to it)
      double tt = std::max(te, t);
      if (dir != 0 && !std::isnan(stop_at)) {
        const double reach = t + (stop_at - x) / (dir * speed_of(c));
        if (reach < tt || k->clamp == ClampState::stationary) tt = std::max(t, reach);
      }
      x += dir * speed_of(c) * (tt - t);
      t = tt;
      dir = direction(k->clamp);
      stop_at = NAN;
      p.t.push_back(t), p.x.push_back(x), p.v.push_back(dir);
      if (dir != 0) {
        // find this move's clamp-off target
        for (const auto& [te2, k2] : cmds) {
          if (te2 > te && k2->clamp == ClampState::stationary) {
            stop_at = k2->stop_at_m;
            break;
          }
        }
      }
    }
    if (dir != 0) {
      const double tt = std::isnan(stop_at) ? std::max(t, horizon) : std::max(t, t + (stop_at - x) / (dir * speed_of(c)));
      x += dir * speed_of(c) * (tt - t);
      t = tt;
      p.t.push_back(t), p.x.push_back(x), p.v.push_back(0);
    }
    return p;
  }

  static double at(const Path& p, double t) {
    if (t <= p.t.front()) return p.x.front();
    for (std::size_t k = 1; k < p.t.size(); ++k) {
      if (t <= p.t[k]) {
        const double dt = p.t[k] - p.t[k - 1];
        return dt <= 0 ? p.x[k] : p.x[k - 1] + (p.x[k] - p.x[k - 1]) * (t - p.t[k - 1]) / dt;
      }
    }
    return p.x.back();
  }

  /// True when sending the members' commands at `effect` keeps every rule they can break.
  bool guard(const std::vector<Member>& members, double effect) const {
    double horizon = effect + 2 * switch_ + 2 * delay_;
    std::vector<const Cmd*> extra(cafes_.size(), nullptr);
    for (const auto& [i, cmd] : members) {
      extra[i] = cmd;
      for (const Cmd& k : cafes_[i].cmds) {
        if (&k != cmd && k.clamp == ClampState::stationary) {
          horizon = std::max(horizon, k.effect_s + 1.0);
          break;
        }
      }
    }
    std::vector<Path> paths;
    for (std::size_t j = 0; j < cafes_.size(); ++j) paths.push_back(predict(static_cast<int>(j), extra[j], effect, horizon));
    const auto check_pair = [&](int a, int b) {
      std::vector<double> ts = paths[a].t;
      ts.insert(ts.end(), paths[b].t.begin(), paths[b].t.end());
      const double need = sc_.required_distance_m(a, b) - 1e-6;
      for (double t : ts) {
        if (t < now_) continue;
        if (at(paths[b], t) - at(paths[a], t) < need) return false;
      }
      return true;
    };
    for (const auto& [i, cmd] : members) {
      if (i > 0 && !check_pair(i - 1, i)) return false;
      if (i + 1 < static_cast<int>(cafes_.size()) && !check_pair(i, i + 1)) return false;
      for (double t : paths[i].t) {
        const double x = at(paths[i], t);
        if (x < sc_.rig.travel_min_m - 1e-6 || x > sc_.rig.travel_max_m + 1e-6) return false;
      }
    }
    if (sc_.rig.drive.max_clamped) {
      std::vector<double> ts;
      for (const Path& p : paths) ts.insert(ts.end(), p.t.begin(), p.t.end());
      for (double t : ts) {
        if (t < now_) continue;
        int moving = 0;
        for (const Path& p : paths) {
          for (std::size_t k = 0; k + 1 < p.t.size(); ++k) {
            if (p.t[k] <= t + 1e-9 && t + 1e-9 < p.t[k + 1] && p.v[k] != 0) {
              ++moving;
              break;
            }
          }
        }
        if (moving > *sc_.rig.drive.max_clamped) return false;
      }
    }
    return true;
  }

  // ---- tasks
  /// Standing still as far as telemetry shows: reported stationary after the last committed
  /// command took effect (the measured lag later than asked), and no cam started since.
  bool stationary(const Cafe& c) const {
    return c.clamp == ClampReport::stationary && c.t >= last_effect_s(c) - 1e-6 &&
           (c.cmds.empty() || !c.cmds.front().sent || c.cmds.front().sent_effect_s - delay_ > now_);
  }

  void task_event(Cafe& c, Entry& e, bool start) {
    // a move (mirror) starts when its clamp-ons take effect (its planned start, shifted with
    // them), which the executive's clock may pass a little after the fact
    const double at = start && !e.dwell ? std::min(now_, e.start_s) : now_;
    if (start ? e.emits_start : e.emits_end) {
      TaskEvent ev{at, c.id, e.task_id, start};
      send(ev);
      log_(to_json(ev));
    }
    if (start) {
      e.started = true;
      e.actual_start_s = at;
    } else {
      e.ended = true;
    }
  }

  void tasks_step() {
    // starts: every member of the task ready (crew sync)
    std::map<std::pair<int, std::string>, std::vector<std::pair<int, Entry*>>> waiting;
    for (std::size_t i = 0; i < cafes_.size(); ++i) {
      Cafe& c = cafes_[i];
      if (c.lost) continue;
      for (Entry& e : c.tasks) {
        if (e.ended) continue;
        if (e.started) {
          const double dur = e.end_s - e.start_s;
          // a dwell lasts its duration; a move (mirror) ends when the CAFE has stopped
          const bool over = now_ >= e.actual_start_s + dur - 1e-9 &&
                            (e.dwell || o_.open_loop || (stationary(c) && c.last_clamp == ClampState::stationary));
          if (over) {
            task_event(c, e, false);
            const double late = e.actual_start_s + dur - e.end_s;
            if (late > 0 && !o_.open_loop) shift_cafe(c, late);
          }
        } else {
          waiting[{e.task, e.phase}].push_back({static_cast<int>(i), &e});
        }
        break;  // one task at a time per CAFE
      }
    }
    for (auto& [key, members] : waiting) {
      if (stopping_) break;  // holding for a re-plan: no new task starts
      const int crew = crew_of(key.first);
      if (static_cast<int>(members.size()) < crew) continue;
      bool ready = true;
      for (const auto& [i, e] : members) {
        Cafe& c = cafes_[i];
        if (o_.open_loop) {
          ready = ready && now_ >= e->start_s - 1e-9;
        } else if (e->dwell) {
          // standing still at the place: one that stopped farther from it than the shortest move
          // it can make (a switch time's travel) is moved there, at most twice; closer than that
          // it starts where it stands (the log shows the error)
          const bool still = stationary(c) && c.last_clamp == ClampState::stationary &&
                             (c.cmds.empty() || (!c.cmds.front().correction && c.cmds.front().effect_s >= e->start_s - 1e-9));
          const bool off = std::abs(e->position_m - c.x) >= correctable_m(c);
          if (still && off && e->corrections < 2) correct(c, *e);
          ready = ready && now_ >= e->start_s - 1e-9 && still && (!off || e->corrections >= 2);
        } else {
          ready = ready && now_ >= e->start_s - 1e-9;
        }
      }
      if (!ready) continue;
      for (auto& [i, e] : members) task_event(cafes_[i], *e, true);
    }
    // a task is done when every member has ended it
    for (std::size_t t = 0; t < done_.size(); ++t) {
      if (done_[t]) continue;
      int ended = 0, total = 0;
      for (const Cafe& c : cafes_) {
        for (const Entry& e : c.tasks) {
          if (e.task != static_cast<int>(t)) continue;
          ++total;
          ended += e.ended;
        }
      }
      if (total > 0 && ended == total) done_[t] = true;
    }
    for (Cafe& c : cafes_) {
      c.tasks.erase(std::remove_if(c.tasks.begin(), c.tasks.end(),
                                   [&](const Entry& e) { return e.ended && done_[e.task]; }),
                    c.tasks.end());
    }
  }

  int crew_of(int task) const { return sc_.tasks[task].crew; }

  /// The shortest move a CAFE can make: its clamp-off's cam starts a switch time after its
  /// clamp-on's (and a telemetry period of margin), m.
  double correctable_m(const Cafe& c) const { return speed_of(c) * (switch_ + 1.0 / rate_); }

  /// Sends CAFE c to the place of task entry e (before the rest of its plan): a clamp-on
  /// toward it and a clamp-off there, guarded like every clamp-on.
  void correct(Cafe& c, Entry& e) {
    ++e.corrections;
    ++report_.corrections;
    const double off = e.position_m - c.x;
    const std::string id = "g" + std::to_string(generation_) + "-" + c.id + "-fix" + std::to_string(report_.corrections);
    Cmd on{id + "-on", off > 0 ? ClampState::upper : ClampState::lower, now_};
    Cmd stop{id + "-off", ClampState::stationary, now_ + switch_ + std::abs(off) / speed_of(c), e.position_m};
    on.correction = stop.correction = true;
    c.cmds.insert(c.cmds.begin(), {on, stop});
  }

  bool finished() const {
    if (stopping_) return false;
    if (!std::all_of(done_.begin(), done_.end(), [](bool d) { return d; })) {
      // nothing left to do but tasks remain: only a re-plan can help
      return false;
    }
    for (const Cafe& c : cafes_) {
      if (c.lost) continue;
      if (!c.cmds.empty() || c.clamp != ClampReport::stationary) return false;
    }
    return true;
  }

  // ---- loss and re-plan
  void detect_lost() {
    for (Cafe& c : cafes_) {
      if (c.lost || c.t < 0) continue;
      // against the latest telemetry of any CAFE: a late burst from the link is no loss
      if (clock_.seen() - c.t > std::max(o_.lost_after_s, 5.0 / rate_)) {
        c.lost = true;
        Fault f{now_, c.id, "lost", "no telemetry from " + c.id + " since t = " + std::to_string(c.t) + " s"};
        log_(to_json(f));
        start_replan("CAFE " + c.id + " lost");
      }
    }
  }

  void start_replan(const std::string& reason) {
    if (stopping_) return;
    stopping_ = true;
    replan_reason_ = reason;
    replan_asked_s_ = now_;
    for (Cafe& c : cafes_) {
      if (c.lost) continue;
      send(StopMessage{c.id});
      json j = to_json(StopMessage{c.id});
      j["sent_s"] = now_;
      log_(j);
      c.last_clamp = ClampState::stationary;
      c.last_issue_s = now_ + switch_;  // the stop's cam may start up to a switch time from now
      c.cmds.clear();
      c.hold_since_s = kInf;
    }
  }

  /// The run ends here: every CAFE onto the stationary cable (a re-plan under way has already
  /// sent that), no task started any more.
  void halt() {
    report_.stopped = true;
    report_.reason = "stopped on request: every CAFE that answers was commanded onto the stationary cable";
    start_replan("stop requested");
  }

  /// When the stops sent at replan_asked_s_ have surely taken effect (a cam may take a switch
  /// time to start and one to turn, then the engage delay), schedule s.
  double stops_effective_s() const { return replan_asked_s_ + 2 * switch_ + delay_; }

  /// Every CAFE that answers reports the stationary cable since the stops took effect.
  bool standing() const {
    if (now_ < stops_effective_s() + 2.0 / rate_) return false;
    for (const Cafe& c : cafes_) {
      if (c.lost) continue;
      if (c.t < stops_effective_s() || c.clamp != ClampReport::stationary) return false;
    }
    return true;
  }

  bool ready_to_replan() const {
    if (!standing()) return false;
    for (const Cafe& c : cafes_) {
      if (c.lost) continue;
      for (const Entry& e : c.tasks) {
        if (e.started && !e.ended) {
          // a crew task with a lost member never ends: it is redone
          bool member_lost = false;
          for (const Cafe& d : cafes_) {
            for (const Entry& f : d.tasks) member_lost = member_lost || (d.lost && f.task == e.task);
          }
          if (!member_lost) return false;
        }
      }
    }
    return true;
  }

  bool replan() {
    const auto wall0 = std::chrono::steady_clock::now();
    Scenario s = sc_;
    s.name = sc_.name + "@" + std::to_string(now_);
    // the measured speed: the median over the CAFEs (one that slips does not set it)
    std::vector<double> factors;
    for (const Cafe& c : cafes_) {
      if (c.factor_samples > 0) factors.push_back(c.factor);
    }
    std::sort(factors.begin(), factors.end());
    const std::size_t nf = factors.size();
    const double factor = nf == 0 ? 1.0 : nf % 2 ? factors[nf / 2] : 0.5 * (factors[nf / 2 - 1] + factors[nf / 2]);
    s.rig.drive.speed_mps = speed_ * factor;
    const int done_now = static_cast<int>(std::count(done_.begin(), done_.end(), true));
    // real time: the rig runs on while the planner thinks; lock-step: it waits
    const double t0_est = now_ + (lockstep_ ? 0.0 : o_.replan_time_limit_s * scale_) + o_.lead_s + delay_;
    for (std::size_t i = 0; i < cafes_.size(); ++i) {
      CafeSpec& c = s.cafes[i];
      const Cafe& k = cafes_[i];
      c.position_m = std::clamp(k.x, s.rig.travel_min_m, s.rig.travel_max_m);
      c.ready_s = 0;
      if (k.lost) {
        c.has_zone = true;
        c.zone_min_m = c.zone_max_m = c.position_m;
      } else if (c.has_zone) {
        c.zone_min_m = std::min(c.zone_min_m, c.position_m);
        c.zone_max_m = std::max(c.zone_max_m, c.position_m);
      }
    }
    // a lost CAFE's neighbours take over its side of the line, up to its body
    std::vector<bool> lost(cafes_.size());
    for (std::size_t i = 0; i < cafes_.size(); ++i) lost[i] = cafes_[i].lost;
    for (std::size_t i = 0; i < cafes_.size(); ++i) {
      if (!lost[i]) continue;
      const double xl = s.cafes[i].position_m;
      for (int j = static_cast<int>(i) - 1; j >= 0 && !lost[j]; --j) {
        if (s.cafes[j].has_zone) s.cafes[j].zone_max_m = std::max(s.cafes[j].zone_max_m, xl - s.required_distance_m(j, static_cast<int>(i)));
      }
      for (std::size_t j = i + 1; j < cafes_.size() && !lost[j]; ++j) {
        if (s.cafes[j].has_zone) s.cafes[j].zone_min_m = std::min(s.cafes[j].zone_min_m, xl + s.required_distance_m(static_cast<int>(i), static_cast<int>(j)));
      }
    }
    // measured positions are the plan's start: where they come closer than the gap rule (a
    // CAFE stopped at the gap limit, measured within noise of it), the nearest positions
    // that keep it (lost CAFEs do not move)
    const std::vector<double> start = feasible_start(s, lost);
    double shifted = 0;
    for (std::size_t i = 0; i < cafes_.size(); ++i) {
      shifted = std::max(shifted, std::abs(start[i] - s.cafes[i].position_m));
      s.cafes[i].position_m = start[i];
    }
    // tasks no CAFE that still answers can reach (under a lost body, beyond it) are abandoned
    std::vector<int> new_index(sc_.tasks.size(), -1);
    int abandoned = 0;
    s.tasks.clear();
    for (std::size_t t = 0; t < sc_.tasks.size(); ++t) {
      if (done_[t]) continue;
      TaskSpec task = sc_.tasks[t];
      // a task named for a lost CAFE goes to any crew
      if (std::any_of(task.cafes.begin(), task.cafes.end(), [&](int m) { return lost[m]; })) task.cafes.clear();
      if (!reachable(s, task, lost)) {
        ++abandoned;
        continue;
      }
      new_index[t] = static_cast<int>(s.tasks.size());
      s.tasks.push_back(task);
    }
    for (TaskSpec& task : s.tasks) {
      std::vector<int> after;
      for (int a : task.after) {
        if (new_index[a] >= 0) after.push_back(new_index[a]);
      }
      task.after = after;
      task.release_s = std::max(0.0, task.release_s - t0_est);
      if (task.due_s) task.due_s = *task.due_s - t0_est;
      if (task.due_s && *task.due_s <= 0) task.due_s.reset();
    }
    PlanOptions po;
    // the budget covers the schedule and its verification too (a few ms for 300 tasks)
    po.time_limit_s = kPlanShare * o_.replan_time_limit_s;
    if (lockstep_) {
      // the same search on any machine: a work limit, the time limit only as a safety net
      po.effort = o_.replan_effort;
      po.time_limit_s = kLockstepPlanLimit_s;
    }
    po.seed = o_.seed;
    po.stagger_s = sc_.options.stagger_s;
    // warm start: each CAFE's remaining tasks in the order it was to do them, with their planned starts
    WarmStart warm;
    for (const Cafe& c : cafes_) {
      if (c.lost) continue;
      WarmStart::Cafe w{c.id, {}, {}};
      for (const Entry& e : c.tasks) {
        if (done_[e.task] || new_index[e.task] < 0) continue;
        w.tasks.push_back(e.task_id);
        w.start_s.push_back(e.start_s);
      }
      warm.cafes.push_back(w);
    }
    po.warm_start = warm;
    PlanResult r = plan(s, po);
    if (r.status == PlanStatus::infeasible || r.status == PlanStatus::timeout) {
      for (TaskSpec& t : s.tasks) t.due_s.reset();
      r = plan(s, po);
    }
    json line{{"type", "replan"}, {"t_s", now_}, {"reason", replan_reason_}, {"tasks", static_cast<int>(s.tasks.size())},
              {"status", to_string(r.status)}, {"speed_mps", s.rig.drive.speed_mps}, {"abandoned", abandoned},
              {"start_shift_m", shifted}};
    ++report_.replans;
    abandoned_ += abandoned;
    if (r.status != PlanStatus::optimal && r.status != PlanStatus::feasible) {
      line["violations"] = 0;
      line["plan_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      line["message"] = r.reason;
      log_(line);
      report_.reason = "re-plan failed: " + r.reason;
      return false;
    }
    const Schedule sch = build_schedule(s, r);
    const std::vector<Violation> v = verify_schedule(s, sch);
    line["makespan_s"] = r.makespan_s;
    line["violations"] = static_cast<int>(v.size());
    line["plan_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (!v.empty()) {
      line["message"] = v.front().rule + ": " + v.front().message;
      log_(line);
      report_.reason = "the re-plan does not verify: " + v.front().message;
      return false;
    }
    // lost CAFEs never get commands (their zone pins them anyway); in real time the rig ran
    // on while the planner thought, perhaps longer than budgeted
    if (!lockstep_) now_ = std::max(now_, clock_.now(wall()));
    const double t0 = std::max(t0_est, now_ + o_.lead_s + delay_);
    line["start_s"] = t0;
    log_(line);
    sc_ = s;
    // each CAFE's own measured speed, now relative to the new plan's
    for (Cafe& c : cafes_) {
      c.factor /= factor;
      for (double& f : c.recent) f /= factor;
    }
    speed_ = s.rig.drive.speed_mps;
    done_before_ += done_now;
    done_.assign(s.tasks.size(), false);
    load(s, sch, t0);
    stopping_ = false;
    return true;
  }

  /// Loads a schedule of `s` whose time 0 is `t0`.
  void load(const Scenario& s, const Schedule& sch, double t0) {
    ++generation_;
    std::map<std::string, int> carry_group;
    for (const CafeSchedule& cs : sch.cafes) {
      const int i = index_of(cs.id);
      if (i < 0) continue;
      Cafe& c = cafes_[i];
      c.cmds.clear();
      c.tasks.clear();
      if (c.lost) continue;
      int k = 0;
      for (const ClampCommand& cc : cs.commands) {
        Cmd cmd;
        cmd.id = "g" + std::to_string(generation_) + "-" + cs.id + "-" + std::to_string(k++);
        cmd.clamp = cc.clamp;
        cmd.effect_s = t0 + cc.t_s + delay_;
        if (cc.clamp == ClampState::stationary) cmd.stop_at_m = position_at(cs.trajectory, cc.t_s + delay_);
        c.cmds.push_back(cmd);
      }
      for (const ScheduledTask& e : cs.tasks) {
        const int t = s.task_index(e.task);
        Entry en;
        en.task = t;
        en.task_id = e.task;
        en.phase = e.phase;
        en.dwell = s.tasks[t].kind != TaskKind::mirror;
        en.emits_start = e.phase != "place";
        en.emits_end = e.phase != "pick";
        en.start_s = t0 + e.start_s;
        en.end_s = t0 + e.end_s;
        en.position_m = e.position_m;
        c.tasks.push_back(en);
      }
      // carry moves: the commands inside (pick end, place start] switch together; a mirror's
      // members start together (their clamp-offs are timed each to its own end place)
      for (const ScheduledTask& e : cs.tasks) {
        const bool mirror = s.tasks[s.task_index(e.task)].kind == TaskKind::mirror;
        if (e.phase != "place" && !mirror) continue;
        double from = e.start_s, to = e.start_s;
        for (const ScheduledTask& p : cs.tasks) {
          if (p.task == e.task && p.phase == "pick") from = p.end_s;
        }
        for (Cmd& cmd : c.cmds) {
          const double eff = cmd.effect_s - t0;
          if (mirror ? cmd.clamp != ClampState::stationary && std::abs(eff - from) < 1e-9 : eff > from - 1e-9 && eff < to + 1e-9) {
            const std::string key = e.task + "#" + std::to_string(std::llround(eff * 1e6));
            auto [it, fresh] = carry_group.emplace(key, static_cast<int>(carry_group.size()));
            (void)fresh;
            cmd.group = it->second;
          }
        }
      }
    }
  }

  Scenario sc_;
  Transport& tr_;
  ExecutiveOptions o_;
  std::function<void(const json&)> log_;
  double speed_ = 0, delay_ = 0, switch_ = 0;
  double scale_ = 1, rate_ = 50;
  int abandoned_ = 0;            ///< tasks given up by the re-plans
  /// How much later than asked the rig's clamp effects come (its engage delay beyond the
  /// rig's engage_delay_s), s: the median of the last measurements (learn_lag), made where
  /// motions begin and where clamp-offs stopped them.
  double lag_s_ = 0;
  std::vector<double> lags_;
  bool lockstep_ = false;        ///< the rig's clock waits for our acks (Hello::lockstep)
  long long sent_ = 0;           ///< messages sent since the last ack
  double now_ = -1;              ///< the rig's time (clock_), s
  RigClock clock_;
  std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();
  double max_duration_ = 0;
  std::vector<Cafe> cafes_;
  std::vector<bool> done_;
  int done_before_ = 0;
  int generation_ = 0;
  bool stopping_ = false;
  double replan_asked_s_ = 0;
  std::string replan_reason_;
  ExecutiveReport report_;
};

}  // namespace

ExecutiveReport run_executive(const Scenario& scenario, const Schedule& schedule, Transport& transport,
                              const ExecutiveOptions& options, const std::function<void(const json&)>& log) {
  Executive e(scenario, schedule, transport, options, log);
  return e.run();
}

}  // namespace cafes::control
