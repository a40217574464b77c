#include "cafes/control/twin.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "cafes/control/transport.hpp"
#include "cafes/core/error.hpp"
#include "cafes/models/sag.hpp"

namespace cafes::control {

namespace {

constexpr double kTolT = 1e-9;

struct PendingCommand {
  std::string id;
  ClampState clamp;
  double start_s;    ///< cam start
  double effect_s;   ///< true effect (start + true delay + jitter)
  bool started = false;
};

struct CafeState {
  std::string id;
  double x = 0;
  int dir = 0;                          ///< current velocity sign
  ClampState clamp = ClampState::stationary;  ///< cable held now
  ClampState target = ClampState::stationary; ///< after the last started cam move
  double last_start_s = -std::numeric_limits<double>::infinity();
  double switching_until_s = -1;
  double factor = 1;                    ///< 1 − slip
  double lost_at_s = std::numeric_limits<double>::infinity();
  bool lost = false;
  std::vector<PendingCommand> pending;  ///< sorted by start
};

}  // namespace

struct Twin::Impl {
  Scenario sc;
  TwinOptions opt;
  Rig true_rig;
  double v = 0;            ///< true strand speed, m/s
  double delay = 0, switch_time = 0, nominal_delay = 0;
  std::vector<CafeState> cafes;
  double t = 0;
  long long next_knot = 1;
  std::mt19937_64 rng;
  std::optional<DynamicsModel> model;
  std::optional<DynamicsStepper> stepper;
  std::vector<double> masses;

  Fault fault(double at, const std::string& cafe, const std::string& code, const std::string& msg) const {
    return Fault{at, cafe, code, msg};
  }

  /// Earliest event time in (t, t1]: a cam start, an effect, a knot, a loss.
  double next_event(double t1) const {
    double best = t1;
    for (const CafeState& c : cafes) {
      for (const PendingCommand& p : c.pending) {
        if (!p.started && p.start_s > t + kTolT) best = std::min(best, p.start_s);
        if (p.effect_s > t + kTolT) best = std::min(best, p.effect_s);
      }
      if (!c.lost && c.lost_at_s > t + kTolT) best = std::min(best, c.lost_at_s);
    }
    if (opt.faults.knot_every_m > 0) best = std::min(best, next_knot * opt.faults.knot_every_m / v);
    return best;
  }

  /// Moves every CAFE to t1 (no event inside), stopping any that hits its travel end or a neighbour.
  void move_to(double t1, std::vector<Fault>& faults) {
    while (t1 > t + kTolT) {
      // first contact in (t, t1]
      double hit = t1;
      for (std::size_t i = 0; i < cafes.size(); ++i) {
        const CafeState& c = cafes[i];
        const double vi = c.dir * v * c.factor;
        if (vi > 0) hit = std::min(hit, t + (sc.rig.travel_max_m - c.x) / vi);
        if (vi < 0) hit = std::min(hit, t + (sc.rig.travel_min_m - c.x) / vi);
        if (i + 1 < cafes.size()) {
          const CafeState& d = cafes[i + 1];
          const double gap = d.x - c.x - 0.5 * (sc.cafes[i].length_m + sc.cafes[i + 1].length_m);
          const double closing = vi - d.dir * v * d.factor;
          if (closing > 0) hit = std::min(hit, t + gap / closing);
        }
      }
      hit = std::max(hit, t);
      integrate(hit);
      if (hit >= t1 - kTolT) break;
      // stop whoever is in contact
      for (std::size_t i = 0; i < cafes.size(); ++i) {
        CafeState& c = cafes[i];
        if (c.dir > 0 && c.x >= sc.rig.travel_max_m - 1e-9) halt(c, "travel", faults);
        if (c.dir < 0 && c.x <= sc.rig.travel_min_m + 1e-9) halt(c, "travel", faults);
        if (i + 1 < cafes.size()) {
          CafeState& d = cafes[i + 1];
          const double gap = d.x - c.x - 0.5 * (sc.cafes[i].length_m + sc.cafes[i + 1].length_m);
          if (gap <= 1e-9 && c.dir * c.factor - d.dir * d.factor > 0) {
            halt(c, "collision", faults);
            halt(d, "collision", faults);
          }
        }
      }
    }
    t = t1;
  }

  void halt(CafeState& c, const std::string& code, std::vector<Fault>& faults) {
    if (c.dir == 0) return;
    c.dir = 0;
    c.clamp = c.target = ClampState::stationary;
    c.pending.clear();
    faults.push_back(fault(t, c.id, code, "CAFE " + c.id + (code == "travel" ? " reached the end of its travel" : " touched a neighbour") +
                                              " at " + std::to_string(c.x) + " m and stopped"));
  }

  void integrate(double t1) {
    if (t1 <= t) return;
    std::vector<double> vel(cafes.size());
    for (std::size_t i = 0; i < cafes.size(); ++i) vel[i] = cafes[i].dir * v * cafes[i].factor;
    if (stepper) stepper->advance(t1, vel, masses);
    for (std::size_t i = 0; i < cafes.size(); ++i) cafes[i].x += vel[i] * (t1 - t);
    t = t1;
  }

  void apply_events(std::vector<Fault>& faults) {
    for (CafeState& c : cafes) {
      if (!c.lost && c.lost_at_s <= t + kTolT) {
        c.lost = true;
        c.pending.clear();
        if (c.target != ClampState::stationary) {
          c.pending.push_back({"lost", ClampState::stationary, t, t + delay, true});
          c.target = ClampState::stationary;
          c.last_start_s = t;
          c.switching_until_s = t + switch_time;
        }
      }
      for (auto it = c.pending.begin(); it != c.pending.end();) {
        if (!it->started && it->start_s <= t + kTolT) {
          if (!is_adjacent(c.target, it->clamp)) {
            faults.push_back(fault(t, c.id, "cam-order", "command " + it->id + " to \"" + cafes::to_string(it->clamp) +
                                                            "\" refused: the cam is going to \"" + cafes::to_string(c.target) + "\""));
            it = c.pending.erase(it);
            continue;
          }
          if (t - c.last_start_s < switch_time - 1e-6) {
            faults.push_back(fault(t, c.id, "switch-time", "command " + it->id + " refused: " +
                                                              std::to_string(t - c.last_start_s) + " s after the last one, less than the switch time " +
                                                              std::to_string(switch_time) + " s"));
            it = c.pending.erase(it);
            continue;
          }
          it->started = true;
          c.target = it->clamp;
          c.last_start_s = t;
          c.switching_until_s = t + switch_time;
        }
        if (it->started && it->effect_s <= t + kTolT) {
          c.clamp = it->clamp;
          c.dir = direction(it->clamp);
          it = c.pending.erase(it);
          continue;
        }
        ++it;
      }
    }
    if (opt.faults.knot_every_m > 0 && next_knot * opt.faults.knot_every_m / v <= t + kTolT) {
      ++next_knot;
      std::vector<double> xs;
      for (CafeState& c : cafes) {
        if (c.dir != 0) c.x = std::clamp(c.x + c.dir * opt.faults.knot_jump_m, sc.rig.travel_min_m, sc.rig.travel_max_m);
        xs.push_back(c.x);
      }
      if (stepper) stepper->set_positions(xs);
    }
  }

  double z_of(std::size_t i) const {
    if (stepper) return stepper->state().z_m[i];
    std::vector<PointLoad> loads;
    for (std::size_t k = 0; k < cafes.size(); ++k) loads.push_back({cafes[k].x, masses[k]});
    return -solve_sag(true_rig, loads).sag_m[i];
  }

  ClampReport report(const CafeState& c) const {
    if (t < c.switching_until_s - kTolT) return ClampReport::switching;
    switch (c.clamp) {
      case ClampState::lower: return ClampReport::lower;
      case ClampState::upper: return ClampReport::upper;
      default: return ClampReport::stationary;
    }
  }
};

Twin::Twin(const Scenario& scenario, const TwinOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.sc = scenario;
  s.opt = options;
  const TwinFaults& f = options.faults;
  CAFES_REQUIRE(options.telemetry_rate_hz > 0, "telemetry rate " << options.telemetry_rate_hz);
  CAFES_REQUIRE(f.speed_error > -1, "speed error " << f.speed_error);
  s.true_rig = scenario.rig;
  if (f.pretension_N) s.true_rig.cables.pretension_N = *f.pretension_N;
  if (f.damping_N_s_per_m) s.true_rig.damping_N_s_per_m = *f.damping_N_s_per_m;
  s.v = scenario.rig.drive.speed_mps * (1 + f.speed_error);
  s.nominal_delay = scenario.rig.clamp.engage_delay_s;
  s.delay = f.engage_delay_s.value_or(s.nominal_delay);
  s.switch_time = f.switch_time_s.value_or(scenario.rig.clamp.switch_time_s);
  s.rng.seed(f.seed);
  std::vector<CafeMotion> motions;
  for (const CafeSpec& c : scenario.cafes) {
    CafeState st;
    st.id = c.id;
    st.x = c.position_m;
    s.cafes.push_back(st);
    s.masses.push_back(c.mass_kg);
    CafeMotion m;
    m.id = c.id;
    m.mass_kg = c.mass_kg;
    m.trajectory = {{0.0, c.position_m}};
    motions.push_back(m);
  }
  for (const auto& [id, slip] : f.slips) {
    const int i = scenario.cafe_index(id);
    if (i < 0) throw InputError("--slip", "unknown CAFE \"" + id + "\"");
    s.cafes[i].factor = 1 - slip;
  }
  for (const auto& [id, at] : f.losses) {
    const int i = scenario.cafe_index(id);
    if (i < 0) throw InputError("--lose", "unknown CAFE \"" + id + "\"");
    s.cafes[i].lost_at_s = at;
  }
  if (options.transients) {
    s.model = make_dynamics_model(s.true_rig, motions);
    std::vector<double> x0;
    for (const CafeState& c : s.cafes) x0.push_back(c.x);
    s.stepper.emplace(*s.model, x0, 0.0);
  }
}

Twin::~Twin() = default;

const Scenario& Twin::scenario() const { return impl_->sc; }
double Twin::time() const { return impl_->t; }
double Twin::true_speed_mps() const { return impl_->v; }
double Twin::telemetry_rate_hz() const { return impl_->opt.telemetry_rate_hz; }

std::vector<Fault> Twin::command(const ClampMessage& cmd, double now_s) {
  Impl& s = *impl_;
  std::vector<Fault> faults;
  const int i = s.sc.cafe_index(cmd.cafe);
  if (i < 0) {
    faults.push_back(s.fault(now_s, cmd.cafe, "unknown-cafe", "no CAFE \"" + cmd.cafe + "\" on this rig"));
    return faults;
  }
  CafeState& c = s.cafes[i];
  if (c.lost) return faults;  // it does not answer
  auto same = std::find_if(c.pending.begin(), c.pending.end(), [&](const PendingCommand& p) { return p.id == cmd.id; });
  if (same != c.pending.end()) {
    if (same->started) {
      faults.push_back(s.fault(now_s, c.id, "late-command", "command " + cmd.id + " cannot be re-timed: its cam has started"));
      return faults;
    }
    c.pending.erase(same);
  }
  PendingCommand p;
  p.id = cmd.id;
  p.clamp = cmd.clamp;
  p.start_s = cmd.effect_s - s.nominal_delay;
  if (p.start_s < now_s) {
    faults.push_back(s.fault(now_s, c.id, "late-command", "command " + cmd.id + " arrived " + std::to_string(now_s - p.start_s) +
                                                            " s after its cam had to start; started now"));
    p.start_s = now_s;
  }
  double jitter = 0;
  if (s.opt.faults.engage_jitter_s > 0) {
    jitter = std::uniform_real_distribution<double>(-s.opt.faults.engage_jitter_s, s.opt.faults.engage_jitter_s)(s.rng);
  }
  p.effect_s = p.start_s + std::max(0.0, s.delay + jitter);
  c.pending.push_back(p);
  std::stable_sort(c.pending.begin(), c.pending.end(),
                   [](const PendingCommand& a, const PendingCommand& b) { return a.start_s < b.start_s; });
  return faults;
}

std::vector<Fault> Twin::stop(const std::string& cafe, double now_s) {
  Impl& s = *impl_;
  std::vector<Fault> faults;
  for (CafeState& c : s.cafes) {
    if (cafe != "*" && c.id != cafe) continue;
    if (c.lost) continue;
    c.pending.erase(std::remove_if(c.pending.begin(), c.pending.end(), [](const PendingCommand& p) { return !p.started; }),
                    c.pending.end());
    if (c.target == ClampState::stationary) continue;
    const double start = std::max(now_s, c.last_start_s + s.switch_time);
    c.pending.push_back({"stop", ClampState::stationary, start, start + s.delay, false});
  }
  return faults;
}

std::vector<Fault> Twin::advance(double t_s) {
  Impl& s = *impl_;
  std::vector<Fault> faults;
  s.apply_events(faults);
  while (s.t < t_s - kTolT) {
    const double te = s.next_event(t_s);
    s.move_to(te, faults);
    s.apply_events(faults);
  }
  return faults;
}

std::vector<Telemetry> Twin::telemetry() {
  Impl& s = *impl_;
  std::vector<Telemetry> out;
  std::normal_distribution<double> noise(0.0, 1.0);
  for (std::size_t i = 0; i < s.cafes.size(); ++i) {
    const CafeState& c = s.cafes[i];
    if (c.lost) continue;
    Telemetry m{s.t, c.id, c.x, s.z_of(i), s.report(c)};
    if (s.opt.faults.noise_m > 0) {
      m.x_m += s.opt.faults.noise_m * noise(s.rng);
      m.z_m += s.opt.faults.noise_m * noise(s.rng);
    }
    out.push_back(m);
  }
  return out;
}

std::vector<Telemetry> Twin::truth() const {
  const Impl& s = *impl_;
  std::vector<Telemetry> out;
  for (std::size_t i = 0; i < s.cafes.size(); ++i) {
    const CafeState& c = s.cafes[i];
    out.push_back(Telemetry{s.t, c.id, c.x, s.z_of(i), s.report(c)});
  }
  return out;
}

TwinRun run_twin(Twin& twin, Transport& transport, const TwinClock& clock, double max_duration_s,
                 const std::function<void(const Telemetry&)>& on_truth, double start_timeout_s,
                 const std::function<bool()>& stop) {
  using Clock = std::chrono::steady_clock;
  const double time_scale = clock.time_scale;
  CAFES_REQUIRE(clock.lockstep || (time_scale > 0 && std::isfinite(time_scale)), "time scale " << time_scale);
  const Scenario& sc = twin.scenario();
  Hello hello;
  hello.rig = sc.rig.name;
  for (const CafeSpec& c : sc.cafes) hello.cafes.push_back(c.id);
  hello.lockstep = clock.lockstep;
  hello.time_scale = time_scale;
  const double rate = twin.telemetry_rate_hz();
  hello.telemetry_rate_hz = rate;
  transport.send(hello);
  TwinRun run;
  // wait for start
  const auto wait_until = Clock::now() + std::chrono::duration<double>(start_timeout_s);
  for (;;) {
    const double left = std::chrono::duration<double>(wait_until - Clock::now()).count();
    if (left <= 0) throw TransportClosed("no start within " + std::to_string(start_timeout_s) + " s");
    if (stop && stop()) {
      run.stopped = true;
      return run;
    }
    const auto m = transport.receive(std::min(left, 0.1));
    if (m && std::holds_alternative<Start>(*m)) break;
    if (m && std::holds_alternative<End>(*m)) return run;
  }
  const auto wall0 = Clock::now();
  const auto sched_now = [&] { return std::chrono::duration<double>(Clock::now() - wall0).count() * time_scale; };
  long long sent = 0;  // messages since the last tick
  const auto send = [&](const Message& m) {
    transport.send(m);
    ++sent;
  };
  const auto publish = [&](const std::vector<Fault>& faults) {
    for (const Fault& f : faults) send(f);
    run.faults += static_cast<long long>(faults.size());
  };
  const auto report = [&] {
    for (const Telemetry& t : twin.truth()) on_truth(t);
    for (const Telemetry& t : twin.telemetry()) send(t), ++run.telemetry_sent;
  };
  /// Obeys one message received at schedule time `now`; true when the run is over.
  const auto obey = [&](const Message& m, double now) {
    if (const auto* c = std::get_if<ClampMessage>(&m)) {
      publish(twin.command(*c, now));
      ++run.commands;
    } else if (const auto* s = std::get_if<StopMessage>(&m)) {
      publish(twin.stop(s->cafe, now));
      ++run.commands;
    }
    return std::holds_alternative<End>(m);
  };
  report();
  bool over = false;
  try {
    for (long long k = 1; !over; ++k) {
      if (stop && stop()) {
        run.stopped = true;
        break;
      }
      const double tk = static_cast<double>(k) / rate;
      if (clock.lockstep) {
        // the telemetry of the last instant is out: wait for every message the executive
        // sends about it (its ack names how many), then advance
        const double t_prev = twin.time();
        transport.send(Tick{t_prev, sent});
        sent = 0;
        long long received = 0;
        std::optional<Ack> ack;
        while (!over && (!ack || received < ack->messages)) {
          const auto m = transport.receive(clock.ack_timeout_s);
          if (!m) throw TransportClosed("no ack of the tick at " + std::to_string(t_prev) + " s within " +
                                        std::to_string(clock.ack_timeout_s) + " s");
          if (const auto* a = std::get_if<Ack>(&*m)) {
            if (std::abs(a->t_s - t_prev) > 1e-9) {
              throw InputError("ack", "acknowledges t = " + std::to_string(a->t_s) + " s, the tick was at " + std::to_string(t_prev) + " s");
            }
            ack = *a;
            continue;
          }
          ++received;
          over = obey(*m, t_prev);
        }
        if (over || tk > max_duration_s) break;
      } else {
        if (tk > max_duration_s) break;
        for (;;) {
          const double left = (tk - sched_now()) / time_scale;
          const auto m = transport.receive(std::max(0.0, left));
          if (!m) break;
          if ((over = obey(*m, std::clamp(sched_now(), twin.time(), tk)))) break;
        }
        if (over) break;
      }
      publish(twin.advance(tk));
      report();
    }
  } catch (const TransportClosed&) {
    // the executive is gone: the run is over
  }
  run.duration_s = twin.time();
  run.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return run;
}

}  // namespace cafes::control
