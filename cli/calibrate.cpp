// `cafes calibrate LOG --scenario SCENARIO [--commands FILE] -o RIG.json [--report FILE]`:
// estimates the rig's drive speed, engage delay, switch time, pretension and vertical
// damping from a pose log (motion-capture CSV or `cafes twin --log`) and the executive's
// command log (control/calibration.hpp); writes the updated rig (`cafes.rig/1`) and, with
// --report, the estimates with their standard errors (`cafes.calibration/1`).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cafes/control/calibration.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"
#include "cafes/core/output.hpp"
#include "cafes/models/rig.hpp"

namespace cafes::cli {

namespace {

struct CalibrateOptions {
  std::string log_path;
  std::string scenario_path;
  std::string commands_path;
  std::string output;
  std::string report;
  bool no_vertical = false;
  bool quiet = false;
  control::CalibrationOptions calibration;
};

int run_calibrate(CalibrateOptions o) {
  if (!(o.calibration.vertical_window_s > 0 && o.calibration.vertical_window_s <= 3600)) {
    throw InputError("--vertical-window", "must be in (0, 3600] s");
  }
  o.calibration.fit_vertical = !o.no_vertical;
  const Scenario sc = load_scenario_file(o.scenario_path);
  const std::vector<control::PoseSample> poses = control::read_pose_log(o.log_path);
  const std::vector<control::LoggedCommand> commands =
      o.commands_path.empty() ? std::vector<control::LoggedCommand>{} : control::read_command_log(o.commands_path);
  const control::CalibrationResult r = control::calibrate(sc, poses, commands, o.calibration);
  const nlohmann::json rig = rig_to_json(r.rig);  // a valid rig: calibrate() takes no estimate that breaks it
  write_output(o.output, rig.dump(1) + "\n");
  if (!o.report.empty()) write_output(o.report, control::to_json(r).dump(1) + "\n");
  if (!o.quiet) {
    std::cerr << "calibrated rig \"" << r.rig.name << "\" from " << r.samples << " samples over " << fmt("%.1f", r.duration_s)
              << " s and " << r.commands << " commands\n";
    for (const control::Estimate& e : r.estimates) {
      char line[200];
      if (e.estimated) {
        std::snprintf(line, sizeof line, "  %-28s %12.6g +- %-10.3g (was %.6g)", e.name.c_str(), e.value, e.std_error, e.prior);
      } else {
        std::snprintf(line, sizeof line, "  %-28s %12.6g  kept: %s", e.name.c_str(), e.value, e.method.c_str());
      }
      std::cerr << line << "\n";
    }
    for (const control::CalibrationFit& f : r.fits) {
      std::cerr << "  fit " << f.name << ": " << f.status << ", " << f.iterations << " iterations, " << f.samples
                << " samples, rms residual " << fmt("%.3g", f.rms_residual_m * 1e3) << " mm\n";
    }
  }
  return 0;
}

}  // namespace

void setup_calibrate(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<CalibrateOptions>();
  auto* sub = app.add_subcommand("calibrate", "estimate a rig's parameters from motion-capture and command logs");
  sub->add_option("LOG", o->log_path, "pose log: CSV t_s,cafe,x_m,z_m or JSON lines of cafes twin --log (- for stdin)")
      ->required();
  sub->add_option("--scenario", o->scenario_path, "scenario JSON of the logged run (its rig is the prior, its CAFEs' masses)")
      ->required();
  sub->add_option("--commands", o->commands_path, "command log of the run (cafes execute --log, JSON lines)");
  sub->add_option("-o,--output", o->output, "calibrated rig JSON (cafes.rig/1), - for stdout")->required();
  sub->add_option("--report", o->report, "estimates with standard errors (cafes.calibration/1), - for stdout");
  sub->add_option("--vertical-window", o->calibration.vertical_window_s,
                  "the vertical fit uses the first S seconds of the log (default 120)");
  sub->add_flag("--no-vertical", o->no_vertical, "skip the vertical fit (pretension, damping)");
  sub->add_flag("-q,--quiet", o->quiet, "no summary on stderr");
  sub->callback([o, &ctx] { ctx.exit_code = run_calibrate(*o); });
}

}  // namespace cafes::cli
