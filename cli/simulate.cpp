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
#include "cafes/models/dynamics.hpp"
#include "cafes/models/simulation_svg.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/simulation.hpp"
#include "cafes/core/format.hpp"

namespace cafes::cli {

namespace {

struct SimulateOptions {
  std::string scenario_path;
  std::string schedule_path;
  std::string output = "-";
  std::string csv_path;
  std::string svg_path;
  ScheduleSimulationOptions sim;  ///< bound to their flags directly
  bool no_drive_coupling = false;
  bool ignore_payloads = false;
};

/// The flag that sets each option the library names by its field.
const std::map<std::string, std::string> kFlagOfField = {
    {"dt_s", "--dt"},
    {"tail_s", "--tail"},
    {"damping_N_s_per_m", "--damping"},
    {"cable_nodes", "--cable-nodes"},
    {"cable_mass_per_m_kg", "--cable-mass-per-m"},
    {"cable_strain_damping_s", "--cable-strain-damping"},
    {"drive_EA_N", "--drive-EA"},
    {"drive_damping_ratio", "--drive-damping-ratio"},
    {"settle_fraction", "--settle-fraction"},
    {"settle_floor_m", "--settle-floor"},
    {"jobs", "--jobs"},
};

/// An option error in the CLI's words: flags instead of field names.
std::string in_flags(std::string text, const SimulateOptions& o) {
  std::map<std::string, std::string> flags = kFlagOfField;
  flags["record_series"] = o.csv_path.empty() ? "--svg" : "--csv";
  for (const auto& [field, flag] : flags) {
    for (std::size_t at = text.find(field); at != std::string::npos; at = text.find(field, at + flag.size())) {
      text.replace(at, field.size(), flag);
    }
  }
  return text;
}

std::string csv_text(const DynamicsModel& model, const SimulationResult& r) {
  const std::size_t n = model.cafes.size();
  std::string out = "t_s";
  for (const CafeMotion& c : model.cafes) out += "," + c.id + "_x_m," + c.id + "_z_m";
  out += ",max_tension_total_N\n";
  char buf[64];
  for (std::size_t s = 0; s < r.t_s.size(); ++s) {
    std::snprintf(buf, sizeof buf, "%.6f", r.t_s[s]);
    out += buf;
    for (std::size_t i = 0; i < n; ++i) {
      std::snprintf(buf, sizeof buf, ",%.9f,%.10g", r.x_m[s * n + i], r.z_m[s * n + i]);
      out += buf;
    }
    std::snprintf(buf, sizeof buf, ",%.6f\n", r.max_tension_total_N[s]);
    out += buf;
  }
  return out;
}

int run_simulate(const SimulateOptions& o) {
  const OutputFiles out({{"-o", o.output}, {"--csv", o.csv_path}, {"--svg", o.svg_path}});
  ScheduleSimulationOptions so = o.sim;
  so.model.drive_tension_coupling = !o.no_drive_coupling;
  so.payloads = !o.ignore_payloads;
  so.record_series = !o.csv_path.empty() || !o.svg_path.empty();
  const Scenario sc = load_scenario_file(o.scenario_path);
  const Schedule sch = load_schedule_file(o.schedule_path);
  ScheduleSimulation sim;
  try {
    sim = simulate(sc, sch, so);
  } catch (const InputError& e) {
    const bool option = e.where() == "record_series" || kFlagOfField.count(e.where()) > 0;
    throw InputError(option ? in_flags(e.where(), o) : e.where(), in_flags(e.reason(), o));
  }
  const DynamicsModel& model = sim.model;
  const SimulationResult& r = sim.result;

  // Everything is computed: now the files.
  out.write({json_text(simulation_to_json(sim)), o.csv_path.empty() ? std::string() : csv_text(model, r),
             o.svg_path.empty() ? std::string() : simulation_svg(sc.name, model, r)});

  std::cerr << "simulated " << fmt("%.4g", r.duration_s) << " s of \"" << sc.name << "\" in "
            << fmt("%.3g", r.wall_time_s) << " s (" << fmt("%.4g", r.real_time_factor) << "x real time, "
            << r.steps << " steps, " << r.restarts << " restarts); peak tension " << fmt("%.1f", r.peak_tension_total_N)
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
  sub->add_option("-o,--output", opts->output, "summary JSON (cafes.simulation/2), default stdout");
  sub->add_option("--csv", opts->csv_path, "time series CSV: t_s,<id>_x_m,<id>_z_m,...,max_tension_total_N");
  sub->add_option("--svg", opts->svg_path, "SVG of vertical displacement vs time with clamp events");
  sub->add_option("--dt", opts->sim.dt_s, "output sampling interval, s (default 0.01)");
  sub->add_option("--tail", opts->sim.tail_s, "simulated time after the last motion, s (default 3)");
  sub->add_option("--damping", opts->sim.model.damping_N_s_per_m, "vertical damping c per CAFE, N·s/m (default: the rig's)");
  sub->add_option("--cable-nodes", opts->sim.model.cable_nodes,
                  "lumped cable mass: nodes per gap between CAFEs/anchors (default 0 = off)");
  sub->add_option("--cable-mass-per-m", opts->sim.model.cable_mass_per_m_kg, "mass per metre of one cable, kg/m (default: the rig's)");
  sub->add_option("--cable-strain-damping", opts->sim.model.cable_strain_damping_s,
                  "Kelvin-Voigt time of the cable segments, s (BA = value * EA; default 0.001)");
  sub->add_flag("--drive-compliance", opts->sim.model.drive_compliance,
                "horizontal compliance of the clamped strand (clamp-on transients)");
  sub->add_option("--drive-EA", opts->sim.model.drive_EA_N, "EA of the clamped strand, N (default: the rig's cable EA)");
  sub->add_option("--drive-damping-ratio", opts->sim.model.drive_damping_ratio,
                  "damping ratio of the CAFE-strand mode (default 0.1)");
  sub->add_flag("--no-drive-coupling", opts->no_drive_coupling,
                "with --drive-compliance: do not feed the strand force into the load-cable tension");
  sub->add_flag("--ignore-payloads", opts->ignore_payloads,
                "simulate without the tasks' payloads (isolates the clamp transients)");
  sub->add_option("--settle-fraction", opts->sim.settle_fraction, "settling band as a fraction of the peak (default 0.05)");
  sub->add_option("--settle-floor", opts->sim.settle_floor_m, "smallest settling band, m (default 1e-6)");
  sub->add_option("--jobs", opts->sim.jobs, "bays integrated at once, 1 to 256 (default: one per hardware thread)")
      ->check(CLI::Range(1, 256));
  sub->callback([opts, &ctx] { ctx.exit_code = run_simulate(*opts); });
}

}  // namespace cafes::cli
