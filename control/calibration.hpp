#pragma once
/// Calibration of a rig from what it did (`cafes calibrate`, docs/control.md#calibration):
/// measured CAFE positions (a motion-capture CSV `t_s,cafe,x_m,z_m`, or the JSON lines of
/// `cafes twin --log`) and the commands the CAFEs obeyed (the log of `cafes execute`) give,
/// by least squares (control/calibration_problem.hpp, solved by Ipopt),
///
/// - the drive speed v and the engage delay d, from x(t): every CAFE follows its commands,
///   the new velocity ±v taking effect d after the cam starts (start positions are fitted
///   too);
/// - the switch time, from the `switching` reports of a log that has them (the interval
///   each cam move is seen switching, averaged);
/// - the pretension per cable (which sets the line's vertical stiffness) and the vertical
///   damping, from z(t): the dynamic model (models/dynamics.hpp) along the fitted
///   trajectories;
///
/// each with its standard error s·√diag((JᵀJ)⁻¹) at the optimum.
///
/// Units: SI; times on the rig's clock (s since `start`), x along the cable from the left
/// anchor (m), z the deflection from the anchor chord, up positive (m).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cafes/control/protocol.hpp"
#include "cafes/planner/motion/scenario.hpp"

namespace cafes::control {

/// One measured pose of one CAFE.
struct PoseSample {
  double t_s = 0;
  std::string cafe;
  double x_m = 0;
  double z_m = 0;
  std::optional<ClampReport> clamp;   ///< twin logs only
};

/// Reads a pose log: CSV with the header `t_s,cafe,x_m,z_m` (motion capture), or JSON
/// lines `{"t_s", "cafe", "x_m", "z_m", "clamp"}` (`cafes twin --log`), told apart by the
/// first character. Strict: unknown columns or keys, missing values, non-finite numbers
/// and times running backwards for a CAFE are InputErrors naming the file and line.
std::vector<PoseSample> read_pose_log(const std::string& path);

/// A command the CAFEs were sent, as the executive's log holds it.
struct LoggedCommand {
  std::string id;          ///< "" for a stop
  std::string cafe;
  bool stop = false;       ///< a `stop`: the stationary cable as soon as the cam allows
  ClampState clamp = ClampState::stationary;
  double effect_s = 0;     ///< clamp: the effect time asked for, s
  double sent_s = 0;       ///< when it was sent, s
};

/// Reads the `clamp` and `stop` lines of an executive log (`cafes execute --log`); the
/// other lines (task events, faults, re-plans) are checked for a `type` and skipped.
std::vector<LoggedCommand> read_command_log(const std::string& path);

struct CalibrationOptions {
  bool fit_kinematics = true;   ///< drive speed and engage delay (needs commands)
  bool fit_vertical = true;     ///< pretension (and damping, with commands)
  /// The vertical fit uses the first `vertical_window_s` of the log (each evaluation
  /// simulates it), s.
  double vertical_window_s = 120;
  /// At most this many position samples in the kinematic fit (evenly thinned beyond).
  int max_position_samples = 200000;
};

/// One estimated parameter.
struct Estimate {
  std::string name;        ///< e.g. "drive.speed_mps"
  double prior = 0;        ///< the rig's value before
  double value = 0;        ///< estimate (= prior when not estimated)
  double std_error = 0;    ///< standard error (0 when not estimated)
  bool estimated = false;
  std::string method;      ///< how, or why not
};

struct CalibrationFit {
  std::string name;        ///< "kinematics" | "vertical"
  std::string status;      ///< Ipopt's return status
  int iterations = 0;
  int samples = 0;
  double rms_residual_m = 0;
  std::vector<std::string> parameters;
  std::vector<double> correlation;   ///< row-major, parameters × parameters
};

struct CalibrationResult {
  Rig rig;                             ///< the rig with the estimates
  std::vector<Estimate> estimates;     ///< in a fixed order (see docs/control.md)
  std::vector<CalibrationFit> fits;
  int samples = 0, commands = 0;
  double duration_s = 0;               ///< time covered by the log, s
};

/// Estimates the rig's parameters from a pose log and (optionally) the command log of the
/// same run on `scenario` (its rig is the prior, its CAFEs' masses and lengths are used).
/// Throws InputError (source "log") for a log that names a CAFE the scenario does not have
/// or lacks one it has, and Infeasible when a fit cannot be made (too few samples). The rig
/// returned is a valid rig document: an estimate that would make it invalid (a pretension at
/// or above the breaking load) is not taken, and its Estimate::method says why.
CalibrationResult calibrate(const Scenario& scenario, const std::vector<PoseSample>& poses,
                            const std::vector<LoggedCommand>& commands, const CalibrationOptions& options = {});

/// `cafes.calibration/1` (data/schemas/calibration.schema.json).
nlohmann::json to_json(const CalibrationResult& result);

}  // namespace cafes::control
