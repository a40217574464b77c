// `cafes simulate SCENARIO SCHEDULE [-o OUT.json] [--csv SERIES.csv] [--svg FILE] [--dt S]`:
// replays a schedule on the dynamic model (models/dynamics.hpp) and reports peak sag,
// transients, settling after every clamp event and tensions.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/output.hpp"
#include "cafes/core/svg.hpp"
#include "cafes/models/dynamics.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/core/format.hpp"

namespace cafes::cli {

namespace {

struct SimulateOptions {
  std::string scenario_path;
  std::string schedule_path;
  std::string output = "-";
  std::string csv_path;
  std::string svg_path;
  double dt_s = 0.01;
  double tail_s = 3.0;
  DynamicsOptions model;  ///< the model options, bound to their flags directly
  bool no_drive_coupling = false;
  double settle_fraction = 0.05;
  double settle_floor_m = 1e-6;
  bool ignore_payloads = false;
};

/// Rounds for JSON output (stable text, physically meaningful digits).
double round_sig(double x, int digits = 9) {
  if (x == 0 || !std::isfinite(x)) return x;
  const double p = std::pow(10.0, digits - 1 - static_cast<int>(std::floor(std::log10(std::abs(x)))));
  return std::round(x * p) / p;
}

void check_option(bool ok, const std::string& option, const std::string& reason) {
  if (!ok) throw InputError(option, reason);
}

/// The CAFEs' motions from the scenario (masses, start positions, payloads) and the
/// schedule (trajectories). Every inconsistency is an InputError naming the schedule path.
std::vector<CafeMotion> motions_from(const Scenario& sc, const Schedule& sch, const std::string& sched_src,
                                     bool ignore_payloads) {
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
    // payloads of the tasks this CAFE does (share of the crew)
    std::map<std::string, double> pick_end;  // carry: start of the pick per task
    for (std::size_t k = 0; k < cs.tasks.size(); ++k) {
      const ScheduledTask& t = cs.tasks[k];
      const int ti = sc.task_index(t.task);
      const std::string tw = where + ".tasks[" + std::to_string(k) + "].task";
      if (ti < 0) throw InputError(tw, "unknown task \"" + t.task + "\" (not in the scenario)");
      const TaskSpec& spec = sc.tasks[ti];
      if (spec.payload_kg <= 0 || ignore_payloads) continue;
      const double share = spec.payload_kg / std::max(1, spec.crew);
      if (spec.kind == TaskKind::carry) {
        // held from the start of the pick to the end of the place (as the schedule's sag_m)
        if (t.phase == "pick") pick_end[t.task] = t.start_s;
        if (t.phase == "place") {
          const auto it = pick_end.find(t.task);
          const double from = it != pick_end.end() ? it->second : t.start_s;
          if (t.end_s > from) m.payloads.push_back({from, t.end_s, share});
        }
      } else if (t.end_s > t.start_s) {
        m.payloads.push_back({t.start_s, t.end_s, share});  // held during the task
      }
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

nlohmann::json result_json(const Scenario& sc, const DynamicsModel& model, const SimulationResult& r,
                           const SimulateOptions& o) {
  nlohmann::json j;
  j["format"] = "cafes.simulation/1";
  j["scenario"] = sc.name;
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
                {"integrator", "runge_kutta_dopri5 (Boost.Odeint), dense output"},
                {"abs_tol", model.options.abs_tol},
                {"rel_tol", model.options.rel_tol}};
  j["settling"] = {{"fraction", o.settle_fraction}, {"floor_m", o.settle_floor_m},
                   {"definition",
                    "last instant after the clamp event (until the next clamp event on the line) at which "
                    "|z - z_static(t)| exceeds max(fraction * peak deviation in that window, floor_m)"}};
  j["peak_tension_N"] = round_sig(r.peak_tension_N);
  j["peak_deviation_m"] = round_sig(r.peak_deviation_m);
  // the largest transient that follows a clamp-on (onto a moving strand)
  double clamp_on_peak = 0;
  for (const ClampEvent& e : r.events) {
    if (e.clamp != ClampState::stationary) clamp_on_peak = std::max(clamp_on_peak, e.peak_deviation_m);
  }
  j["clamp_on_peak_deviation_m"] = round_sig(clamp_on_peak);
  j["payloads"] = !o.ignore_payloads;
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
                         {"peak_tension_N", round_sig(c.peak_tension_N)},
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

std::string csv_text(const DynamicsModel& model, const SimulationResult& r) {
  const std::size_t n = model.cafes.size();
  std::string out = "t_s";
  for (const CafeMotion& c : model.cafes) out += "," + c.id + "_x_m," + c.id + "_z_m";
  out += ",max_tension_N\n";
  char buf[64];
  for (std::size_t s = 0; s < r.t_s.size(); ++s) {
    std::snprintf(buf, sizeof buf, "%.6f", r.t_s[s]);
    out += buf;
    for (std::size_t i = 0; i < n; ++i) {
      std::snprintf(buf, sizeof buf, ",%.9f,%.10g", r.x_m[s * n + i], r.z_m[s * n + i]);
      out += buf;
    }
    std::snprintf(buf, sizeof buf, ",%.6f\n", r.max_tension_N[s]);
    out += buf;
  }
  return out;
}

/// Vertical displacement (mm) vs time per CAFE, min/max-decimated to about `buckets`
/// columns so long runs keep their envelope; clamp events as vertical lines.
std::string svg_text(const Scenario& sc, const DynamicsModel& model, const SimulationResult& r) {
  const std::size_t n = model.cafes.size(), ns = r.t_s.size();
  svg::Chart chart;
  chart.title = "Vertical displacement of each CAFE (" + sc.name + ")";
  chart.x_label = "time, s";
  chart.y_label = "z, mm (up; sag = -z)";
  chart.width = 960;
  chart.height = 480;
  const std::size_t buckets = 1500;
  const std::size_t per = std::max<std::size_t>(1, ns / buckets);
  for (std::size_t i = 0; i < n; ++i) {
    svg::Series s;
    s.label = model.cafes[i].id;
    for (std::size_t b = 0; b < ns; b += per) {
      const std::size_t e = std::min(ns, b + per);
      std::size_t lo = b, hi = b;
      for (std::size_t k = b; k < e; ++k) {
        if (r.z_m[k * n + i] < r.z_m[lo * n + i]) lo = k;
        if (r.z_m[k * n + i] > r.z_m[hi * n + i]) hi = k;
      }
      const std::size_t first = std::min(lo, hi), second = std::max(lo, hi);
      s.points.emplace_back(r.t_s[first], r.z_m[first * n + i] * 1000);
      if (second != first) s.points.emplace_back(r.t_s[second], r.z_m[second * n + i] * 1000);
    }
    chart.series.push_back(std::move(s));
  }
  const bool labels = r.events.size() <= 40;
  for (const ClampEvent& e : r.events) {
    if (e.t_s > r.duration_s) continue;
    const char* arrow = e.clamp == ClampState::upper ? "+" : e.clamp == ClampState::lower ? "-" : "0";
    chart.x_refs.emplace_back(e.t_s, labels ? model.cafes[e.cafe].id + arrow : std::string());
  }
  return chart.render();
}

int run_simulate(const SimulateOptions& o) {
  check_option(o.dt_s > 0 && std::isfinite(o.dt_s), "--dt", "must be a finite number > 0 s");
  check_option(o.tail_s >= 0 && std::isfinite(o.tail_s), "--tail", "must be a finite number >= 0 s");
  check_option(!o.model.damping_N_s_per_m || (*o.model.damping_N_s_per_m >= 0 && std::isfinite(*o.model.damping_N_s_per_m)),
               "--damping", "must be a finite number >= 0 N·s/m");
  check_option(o.model.cable_nodes >= 0 && o.model.cable_nodes <= 200, "--cable-nodes", "must be in [0, 200]");
  check_option(!o.model.cable_mass_per_m_kg || (*o.model.cable_mass_per_m_kg >= 0 && std::isfinite(*o.model.cable_mass_per_m_kg)),
               "--cable-mass-per-m", "must be a finite number >= 0 kg/m");
  check_option(o.model.cable_strain_damping_s >= 0 && std::isfinite(o.model.cable_strain_damping_s), "--cable-strain-damping",
               "must be a finite number >= 0 s");
  check_option(!o.model.drive_EA_N || (*o.model.drive_EA_N > 0 && std::isfinite(*o.model.drive_EA_N)), "--drive-EA",
               "must be a finite number > 0 N");
  check_option(o.model.drive_damping_ratio >= 0 && std::isfinite(o.model.drive_damping_ratio), "--drive-damping-ratio",
               "must be a finite number >= 0");
  check_option(o.settle_fraction > 0 && o.settle_fraction < 1, "--settle-fraction", "must be in (0, 1)");
  check_option(o.settle_floor_m >= 0 && std::isfinite(o.settle_floor_m), "--settle-floor", "must be >= 0 m");

  const OutputFiles out({{"-o", o.output}, {"--csv", o.csv_path}, {"--svg", o.svg_path}});
  const Scenario sc = load_scenario_file(o.scenario_path);
  const Schedule sch = load_schedule_file(o.schedule_path);
  std::vector<CafeMotion> motions = motions_from(sc, sch, o.schedule_path, o.ignore_payloads);

  DynamicsOptions d = o.model;
  d.drive_tension_coupling = !o.no_drive_coupling;
  if (o.model.cable_nodes > 0) {
    const double mu = o.model.cable_mass_per_m_kg.value_or(sc.rig.cables.mass_per_m_kg);
    check_option(mu > 0, "--cable-nodes", "the rig's cables have no mass (cables.mass_per_m_kg = 0); give --cable-mass-per-m");
    check_option(sc.rig.supports_m.empty(), "--cable-nodes", "lumped cable nodes are not available on rigs with intermediate supports");
  }
  const DynamicsModel model = make_dynamics_model(sc.rig, std::move(motions), d);
  SimulationSettings s;
  s.dt_s = o.dt_s;
  s.tail_s = o.tail_s;
  s.t_end_s = std::max(model.last_motion_s, sch.makespan_s) + o.tail_s;
  s.settle_fraction = o.settle_fraction;
  s.settle_floor_m = o.settle_floor_m;
  s.record_series = !o.csv_path.empty() || !o.svg_path.empty();
  const SimulationResult r = simulate(model, s);

  // Everything is computed: now the files.
  out.write({json_text(result_json(sc, model, r, o)), o.csv_path.empty() ? std::string() : csv_text(model, r),
             o.svg_path.empty() ? std::string() : svg_text(sc, model, r)});

  std::cerr << "simulated " << fmt("%.4g", r.duration_s) << " s of \"" << sc.name << "\" in "
            << fmt("%.3g", r.wall_time_s) << " s (" << fmt("%.4g", r.real_time_factor) << "x real time, "
            << r.steps << " steps, " << r.restarts << " restarts); peak tension " << fmt("%.1f", r.peak_tension_N)
            << " N\n";
  double clamp_on_peak = 0;
  for (const ClampEvent& e : r.events) {
    if (e.clamp != ClampState::stationary) clamp_on_peak = std::max(clamp_on_peak, e.peak_deviation_m);
  }
  std::cerr << "largest transient after a clamp-on " << fmt("%.2f", clamp_on_peak * 1e6) << " um\n";
  for (const CafeDynamics& c : r.cafes) {
    std::cerr << "  " << c.id << ": peak sag " << fmt("%.3f", c.peak_sag_m * 1000) << " mm, peak transient "
              << fmt("%.2f", c.peak_deviation_m * 1e6) << " um, settling " << fmt("%.3f", c.settling_time_s) << " s over "
              << c.events.size() << " clamp events";
    if (model.options.drive_compliance) {
      std::cerr << ", peak position error " << fmt("%.3f", c.peak_position_error_m * 1000) << " mm, peak speed "
                << fmt("%.4f", c.peak_speed_mps) << " m/s";
    }
    std::cerr << "\n";
  }
  return 0;
}

}  // namespace

void setup_simulate(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<SimulateOptions>();
  auto* sub = app.add_subcommand("simulate", "replay a schedule on the dynamic spring-mass model");
  sub->add_option("SCENARIO", opts->scenario_path, "scenario JSON (cafes.scenario/1), - for stdin")->required();
  sub->add_option("SCHEDULE", opts->schedule_path, "schedule JSON (cafes.schedule/1)")->required();
  sub->add_option("-o,--output", opts->output, "summary JSON (cafes.simulation/1), default stdout");
  sub->add_option("--csv", opts->csv_path, "time series CSV: t_s,<id>_x_m,<id>_z_m,...,max_tension_N");
  sub->add_option("--svg", opts->svg_path, "SVG of vertical displacement vs time with clamp events");
  sub->add_option("--dt", opts->dt_s, "output sampling interval, s (default 0.01)");
  sub->add_option("--tail", opts->tail_s, "simulated time after the last motion, s (default 3)");
  sub->add_option("--damping", opts->model.damping_N_s_per_m, "vertical damping c per CAFE, N·s/m (default: the rig's)");
  sub->add_option("--cable-nodes", opts->model.cable_nodes,
                  "lumped cable mass: nodes per gap between CAFEs/anchors (default 0 = off)");
  sub->add_option("--cable-mass-per-m", opts->model.cable_mass_per_m_kg, "mass per metre of one cable, kg/m (default: the rig's)");
  sub->add_option("--cable-strain-damping", opts->model.cable_strain_damping_s,
                  "Kelvin-Voigt time of the cable segments, s (BA = value * EA; default 0.001)");
  sub->add_flag("--drive-compliance", opts->model.drive_compliance,
                "horizontal compliance of the clamped strand (clamp-on transients)");
  sub->add_option("--drive-EA", opts->model.drive_EA_N, "EA of the clamped strand, N (default: the rig's cable EA)");
  sub->add_option("--drive-damping-ratio", opts->model.drive_damping_ratio,
                  "damping ratio of the CAFE-strand mode (default 0.1)");
  sub->add_flag("--no-drive-coupling", opts->no_drive_coupling,
                "with --drive-compliance: do not feed the strand force into the load-cable tension");
  sub->add_flag("--ignore-payloads", opts->ignore_payloads,
                "simulate without the tasks' payloads (isolates the clamp transients)");
  sub->add_option("--settle-fraction", opts->settle_fraction, "settling band as a fraction of the peak (default 0.05)");
  sub->add_option("--settle-floor", opts->settle_floor_m, "smallest settling band, m (default 1e-6)");
  sub->callback([opts, &ctx] { ctx.exit_code = run_simulate(*opts); });
}

}  // namespace cafes::cli
