// Replaying a schedule on the dynamic model and the `cafes.simulation/2` document.
#include "cafes/planner/motion/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/core/version.hpp"

namespace cafes {

namespace {

/// Rounds for JSON output (stable text, physically meaningful digits).
double round_sig(double x, int digits = 9) {
  if (x == 0 || !std::isfinite(x)) return x;
  const double p = std::pow(10.0, digits - 1 - static_cast<int>(std::floor(std::log10(std::abs(x)))));
  return std::round(x * p) / p;
}

}  // namespace

std::vector<CafeMotion> cafe_motions(const Scenario& sc, const Schedule& sch, const std::string& sched_src,
                                     bool payloads) {
  const double S = sc.rig.span_m;
  std::vector<CafeMotion> out(sc.cafes.size());
  std::vector<bool> seen(sc.cafes.size(), false);
  for (std::size_t i = 0; i < sc.cafes.size(); ++i) {
    out[i].id = sc.cafes[i].id;
    out[i].mass_kg = sc.cafes[i].mass_kg;
    out[i].trajectory = {{0.0, sc.cafes[i].position_m}};
  }
  for (std::size_t ci = 0; ci < sch.cafes.size(); ++ci) {
    const CafeSchedule& cs = sch.cafes[ci];
    const std::string where = sched_src + ": $.cafes[" + std::to_string(ci) + "]";
    const int idx = sc.cafe_index(cs.id);
    if (idx < 0) throw InputError(where + ".id", "unknown CAFE \"" + cs.id + "\" (not in the scenario)");
    if (seen[idx]) throw InputError(where + ".id", "CAFE \"" + cs.id + "\" appears twice");
    seen[idx] = true;
    CafeMotion& m = out[idx];
    if (!cs.trajectory.empty()) {
      m.trajectory.clear();
      for (std::size_t k = 0; k < cs.trajectory.size(); ++k) {
        const Knot& kn = cs.trajectory[k];
        const std::string kw = where + ".trajectory[" + std::to_string(k) + "]";
        if (!(std::isfinite(kn.t_s) && kn.t_s >= 0)) throw InputError(kw + ".t_s", "time must be finite and >= 0");
        if (!(kn.position_m > 0 && kn.position_m < S)) {
          throw InputError(kw + ".position_m", "position " + fmt("%.6g", kn.position_m) + " m is outside the line (0, " +
                                                   fmt("%.6g", S) + ") m");
        }
        if (k == 0 && std::abs(kn.position_m - sc.cafes[idx].position_m) > 1e-6) {
          throw InputError(kw + ".position_m", "the trajectory starts at " + fmt("%.6g", kn.position_m) +
                                                   " m but the scenario puts CAFE \"" + cs.id + "\" at " +
                                                   fmt("%.6g", sc.cafes[idx].position_m) + " m");
        }
        if (k > 0) {
          const Knot& pk = cs.trajectory[k - 1];
          if (kn.t_s < pk.t_s) throw InputError(kw + ".t_s", "knot times must not decrease");
          const double dt = kn.t_s - pk.t_s, dx = std::abs(kn.position_m - pk.position_m);
          const double vmax = sch.speed_mps > 0 ? sch.speed_mps : sc.rig.drive.speed_mps;
          if (dx > vmax * dt * (1 + 1e-6) + 1e-6) {
            throw InputError(kw + ".position_m", "moves " + fmt("%.6g", dx) + " m in " + fmt("%.6g", dt) +
                                                     " s, faster than the strand speed " + fmt("%.6g", vmax) + " m/s");
          }
        }
        m.trajectory.push_back(kn);
      }
    }
    for (std::size_t k = 0; k < cs.tasks.size(); ++k) {
      const ScheduledTask& t = cs.tasks[k];
      if (sc.task_index(t.task) < 0) {
        throw InputError(where + ".tasks[" + std::to_string(k) + "].task",
                         "unknown task \"" + t.task + "\" (not in the scenario)");
      }
    }
  }
  // the payloads each CAFE holds (its share of its tasks', as the schedule's sag_m)
  if (payloads) {
    for (const PayloadHold& h : payload_holds(sc, sch)) {
      if (h.end_s > h.start_s) out[h.cafe].payloads.push_back({h.start_s, h.end_s, h.mass_kg});
    }
  }
  // CAFEs keep their order on the line (no passing): check at every knot time.
  std::vector<double> times;
  for (const CafeMotion& m : out) {
    for (const Knot& k : m.trajectory) times.push_back(k.t_s);
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  for (double t : times) {
    for (std::size_t i = 1; i < out.size(); ++i) {
      const double a = position_at(out[i - 1].trajectory, t), b = position_at(out[i].trajectory, t);
      if (!(b > a)) {
        throw InputError(sched_src + ": $.cafes", "CAFEs \"" + out[i - 1].id + "\" and \"" + out[i].id +
                                                      "\" cross or touch at t = " + fmt("%.6g", t) + " s (" +
                                                      fmt("%.6g", a) + " m, " + fmt("%.6g", b) + " m)");
      }
    }
  }
  return out;
}

nlohmann::json simulation_to_json(const ScheduleSimulation& sim) {
  const DynamicsModel& model = sim.model;
  const SimulationResult& r = sim.result;
  const ScheduleSimulationOptions& o = sim.options;
  nlohmann::json j;
  j["format"] = "cafes.simulation/2";
  j["generator"] = generator();
  j["scenario"] = sim.scenario;
  j["duration_s"] = round_sig(r.duration_s);
  j["real_time_factor"] = round_sig(r.real_time_factor, 4);
  j["wall_time_s"] = round_sig(r.wall_time_s, 4);
  j["model"] = {{"sag_model", to_string(model.rig.sag_model)},
                {"damping_N_s_per_m", model.damping_N_s_per_m},
                {"cable_nodes", model.options.cable_nodes},
                {"cable_mass_per_m_kg", model.cable_mass_per_m_kg},
                {"drive_compliance", model.options.drive_compliance},
                {"drive_EA_N", model.options.drive_compliance ? nlohmann::json(model.drive_EA_N) : nlohmann::json()},
                {"drive_damping_ratio", model.options.drive_damping_ratio},
                {"drive_tension_coupling", model.options.drive_compliance && model.options.drive_tension_coupling},
                {"integrator", model.implicit ? "rosenbrock4 (Boost.Odeint, structured stage solves), dense output"
                                              : "runge_kutta_dopri5 (Boost.Odeint), dense output"},
                {"abs_tol", model.options.abs_tol},
                {"rel_tol", model.options.rel_tol}};
  j["settling"] = {{"fraction", o.settle_fraction}, {"floor_m", o.settle_floor_m},
                   {"definition",
                    "last instant after the clamp event (until the next clamp event on the line) at which "
                    "|z - z_static(t)| exceeds max(fraction * peak deviation in that window, floor_m)"}};
  j["peak_tension_total_N"] = round_sig(r.peak_tension_total_N);
  j["peak_deviation_m"] = round_sig(r.peak_deviation_m);
  // the largest transient that follows a clamp-on (onto a moving strand)
  double clamp_on_peak = 0;
  for (const ClampEvent& e : r.events) {
    if (e.clamp != ClampState::stationary) clamp_on_peak = std::max(clamp_on_peak, e.peak_deviation_m);
  }
  j["clamp_on_peak_deviation_m"] = round_sig(clamp_on_peak);
  j["payloads"] = o.payloads;
  j["steps"] = r.steps;
  j["rhs_evaluations"] = r.rhs_evaluations;
  j["restarts"] = r.restarts;
  nlohmann::json cafes = nlohmann::json::array();
  for (const CafeDynamics& c : r.cafes) {
    nlohmann::json cj = {{"id", c.id},
                         {"peak_sag_m", round_sig(c.peak_sag_m)},
                         {"peak_sag_time_s", round_sig(c.peak_sag_time_s)},
                         {"peak_deviation_m", round_sig(c.peak_deviation_m)},
                         {"settling_time_s", round_sig(c.settling_time_s)},
                         {"peak_tension_total_N", round_sig(c.peak_tension_total_N)},
                         {"peak_position_error_m", round_sig(c.peak_position_error_m)},
                         {"peak_speed_mps", round_sig(c.peak_speed_mps)}};
    nlohmann::json evs = nlohmann::json::array();
    for (int k : c.events) {
      const ClampEvent& e = r.events[k];
      evs.push_back({{"t_s", round_sig(e.t_s)},
                     {"clamp", to_string(e.clamp)},
                     {"peak_deviation_m", round_sig(e.peak_deviation_m)},
                     {"settling_time_s", round_sig(e.settling_time_s)},
                     {"settled", e.settled},
                     {"window_end_s", round_sig(e.window_end_s)}});
    }
    cj["clamp_events"] = std::move(evs);
    cafes.push_back(std::move(cj));
  }
  j["cafes"] = std::move(cafes);
  return j;
}

namespace {

/// Work limits of a schedule replay (docs/limits.md), checked before the work starts.
constexpr double kMinDt_s = 1e-4;                 ///< dt floor, s
constexpr double kMaxDt_s = 3600;                 ///< dt ceiling, s
constexpr double kMaxTail_s = 86400;              ///< tail ceiling, s
constexpr double kMaxDuration_s = 1e6;            ///< simulated time (schedule end + tail), s
constexpr long long kMaxSamples = 10'000'000;     ///< duration / dt
constexpr long long kMaxSeriesValues = 20'000'000;  ///< samples × CAFEs kept with record_series
constexpr long long kMaxSteps = 200'000'000;      ///< integrator steps (the run stops beyond)

void check_option(bool ok, const std::string& option, const std::string& reason) {
  if (!ok) throw InputError(option, reason);
}

}  // namespace

void validate(const ScheduleSimulationOptions& o) {
  const DynamicsOptions& m = o.model;
  check_option(o.dt_s >= kMinDt_s && o.dt_s <= kMaxDt_s, "dt_s",
               "must be in [" + fmt("%g", kMinDt_s) + ", " + fmt("%g", kMaxDt_s) + "] s");
  check_option(o.tail_s >= 0 && o.tail_s <= kMaxTail_s, "tail_s", "must be in [0, " + fmt("%g", kMaxTail_s) + "] s");
  check_option(!m.damping_N_s_per_m || (*m.damping_N_s_per_m >= 0 && std::isfinite(*m.damping_N_s_per_m)),
               "damping_N_s_per_m", "must be a finite number >= 0 N·s/m");
  check_option(m.cable_nodes >= 0 && m.cable_nodes <= 200, "cable_nodes", "must be in [0, 200]");
  check_option(!m.cable_mass_per_m_kg || (*m.cable_mass_per_m_kg >= 0 && std::isfinite(*m.cable_mass_per_m_kg)),
               "cable_mass_per_m_kg", "must be a finite number >= 0 kg/m");
  check_option(m.cable_strain_damping_s >= 0 && std::isfinite(m.cable_strain_damping_s), "cable_strain_damping_s",
               "must be a finite number >= 0 s");
  check_option(!m.drive_EA_N || (*m.drive_EA_N > 0 && std::isfinite(*m.drive_EA_N)), "drive_EA_N",
               "must be a finite number > 0 N");
  check_option(m.drive_damping_ratio >= 0 && std::isfinite(m.drive_damping_ratio), "drive_damping_ratio",
               "must be a finite number >= 0");
  check_option(o.settle_fraction > 0 && o.settle_fraction < 1, "settle_fraction", "must be in (0, 1)");
  check_option(o.settle_floor_m >= 0 && std::isfinite(o.settle_floor_m), "settle_floor_m", "must be >= 0 m");
  check_option(o.jobs >= 0 && o.jobs <= 256, "jobs", "must be in [1, 256] (0: one per hardware thread)");
}

ScheduleSimulation simulate(const Scenario& sc, const Schedule& sch, const ScheduleSimulationOptions& o) {
  validate(o);
  validate(sc);
  std::vector<CafeMotion> motions = cafe_motions(sc, sch, sch.source, o.payloads);
  if (o.model.cable_nodes > 0) {
    const double mu = o.model.cable_mass_per_m_kg.value_or(sc.rig.cables.mass_per_m_kg);
    check_option(mu > 0, "cable_nodes",
                 "the rig's cables have no mass (cables.mass_per_m_kg = 0); give cable_mass_per_m_kg");
  }
  ScheduleSimulation sim;
  sim.scenario = sc.name;
  sim.options = o;
  sim.options.terminate = nullptr;  // a finished replay keeps no caller's callback
  sim.model = make_dynamics_model(sc.rig, std::move(motions), o.model);
  SimulationSettings s;
  s.dt_s = o.dt_s;
  s.tail_s = o.tail_s;
  s.t_end_s = std::max(sim.model.last_motion_s, sch.makespan_s) + o.tail_s;
  check_option(*s.t_end_s <= kMaxDuration_s, sch.source,
               "the run would simulate " + fmt("%.6g", *s.t_end_s) + " s (schedule end + tail_s), above the limit of " +
                   fmt("%g", kMaxDuration_s) + " s");
  const long long samples = sample_count(*s.t_end_s, s.dt_s);
  check_option(samples <= kMaxSamples, "dt_s",
               fmt("%.6g", *s.t_end_s) + " s at this interval is " + std::to_string(samples) +
                   " samples, above the limit of " + std::to_string(kMaxSamples) + "; use a larger dt_s");
  s.max_samples = kMaxSamples;
  s.max_steps = kMaxSteps;
  s.settle_fraction = o.settle_fraction;
  s.settle_floor_m = o.settle_floor_m;
  s.record_series = o.record_series;
  s.jobs = o.jobs;
  s.terminate = o.terminate;
  if (s.record_series) {
    const double values = static_cast<double>(samples) * static_cast<double>(sim.model.cafes.size());
    check_option(values <= static_cast<double>(kMaxSeriesValues), "record_series",
                 "the series would hold " + fmt("%.6g", values) + " values (samples x CAFEs), above the limit of " +
                     std::to_string(kMaxSeriesValues) + "; use a larger dt_s");
  }
  try {
    sim.result = simulate(sim.model, s);
  } catch (const SimulationLimitExceeded& e) {
    throw InputError(sch.source, std::string(e.what()) + ": the run needs more integrator steps than the limit");
  }
  return sim;
}

}  // namespace cafes
