// Calibration (control/calibration.hpp): the gradient handed to Ipopt against finite
// differences, recovery of known parameters from twin logs with seeded noise, the CLI.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "cafes/control/calibration.hpp"
#include "cafes/control/calibration_problem.hpp"
#include "cafes/control/twin.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/models/rig.hpp"
#include "tests/support/cli_util.hpp"

using namespace cafes;
using namespace cafes::control;
using cafes::test::file_exists;
using cafes::test::read_file;
using cafes::test::run_cafes;
using cafes::test::source_path;
using cafes::test::temp_dir;
using cafes::test::write_file;

namespace {

struct TwinRecording {
  std::vector<PoseSample> poses;
  std::vector<LoggedCommand> commands;
};

/// Every CAFE of the scenario shuttles out and back (about 1.2 s each way, CAFE i starting
/// 0.4·i s later) every 6 s; each command is sent 0.5 s before its cam must start. The twin's true
/// state is sampled at its telemetry rate with seeded Gaussian noise added (x and z apart).
TwinRecording record(const Scenario& sc, const TwinOptions& options, double duration_s, double x_noise_m,
                     double z_noise_m, std::uint64_t seed) {
  Twin twin(sc, options);
  const double nominal = sc.rig.clamp.engage_delay_s;
  std::mt19937_64 rng(seed);
  // effect times at random phases of the 50 Hz sampling (as a real executive's are)
  std::uniform_real_distribution<double> phase(0.0, 0.05);
  std::vector<LoggedCommand> plan;
  for (std::size_t i = 0; i < sc.cafes.size(); ++i) {
    int k = 0;
    for (double t0 = 1.0 + 0.4 * static_cast<double>(i); t0 + 6 < duration_s; t0 += 6) {
      const std::pair<double, ClampState> steps[] = {
          {t0, ClampState::upper}, {t0 + 1.2, ClampState::stationary}, {t0 + 3, ClampState::lower}, {t0 + 4.2, ClampState::stationary}};
      for (const auto& [effect, clamp] : steps) {
        LoggedCommand c;
        c.id = sc.cafes[i].id + "-" + std::to_string(k++);
        c.cafe = sc.cafes[i].id;
        c.clamp = clamp;
        c.effect_s = effect + phase(rng);
        c.sent_s = effect - nominal - 0.5;
        plan.push_back(c);
      }
    }
  }
  std::stable_sort(plan.begin(), plan.end(), [](const LoggedCommand& a, const LoggedCommand& b) { return a.sent_s < b.sent_s; });
  TwinRecording out;
  std::normal_distribution<double> unit(0.0, 1.0);
  std::size_t next = 0;
  const double dt = 1.0 / twin.telemetry_rate_hz();
  for (long long k = 0; static_cast<double>(k) * dt <= duration_s; ++k) {
    const double t = static_cast<double>(k) * dt;
    while (next < plan.size() && plan[next].sent_s <= t) {
      const LoggedCommand& c = plan[next++];
      REQUIRE(twin.command(ClampMessage{c.id, c.cafe, c.clamp, c.effect_s}, twin.time()).empty());
      LoggedCommand sent = c;
      sent.sent_s = twin.time();
      out.commands.push_back(sent);
    }
    REQUIRE(twin.advance(t).empty());
    for (Telemetry m : twin.truth()) {
      out.poses.push_back({m.t_s, m.cafe, m.x_m + x_noise_m * unit(rng), m.z_m + z_noise_m * unit(rng), m.clamp});
    }
  }
  return out;
}

const Estimate& find(const CalibrationResult& r, const std::string& name) {
  for (const Estimate& e : r.estimates) {
    if (e.name == name) return e;
  }
  FAIL("no estimate " << name);
  throw;
}

}  // namespace

TEST_CASE("calibration: the kinematic Jacobian handed to Ipopt matches central differences", "[calibration]") {
  const std::uint64_t seed = GENERATE(1, 2, 3);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<CamStart>> starts(2);
  const ClampState cycle[] = {ClampState::upper, ClampState::stationary, ClampState::lower, ClampState::stationary};
  for (auto& s : starts) {
    double t = 0.5 + u(rng);
    for (int k = 0; k < 8; ++k, t += 0.5 + 2 * u(rng)) s.push_back({t, cycle[k % 4]});
  }
  std::vector<PositionSample> samples;
  for (int k = 0; k < 200; ++k) samples.push_back({k % 2, 20 * u(rng), 0.5});
  const KinematicProblem p(starts, samples, 0.1, 0.15, {0.3, 0.9});
  const int n = p.parameters(), m = p.residuals();
  std::vector<double> x{0.09 + 0.02 * u(rng), 0.1 + 0.1 * u(rng), 0.3, 0.9};
  std::vector<double> J(static_cast<std::size_t>(m) * n), rp(m), rm(m);
  p.jacobian(x.data(), J.data());
  for (int j = 0; j < n; ++j) {
    const double h = 1e-7;
    std::vector<double> q = x;
    q[j] += h;
    p.residual(q.data(), rp.data());
    q[j] -= 2 * h;
    p.residual(q.data(), rm.data());
    for (int k = 0; k < m; ++k) {
      INFO("parameter " << j << ", sample " << k << " at t = " << samples[k].t_s);
      CHECK((rp[k] - rm[k]) / (2 * h) == Approx(J[k * n + j]).margin(1e-6));
    }
  }
}

TEST_CASE("calibration: the covariance of a straight-line fit is the textbook one", "[calibration]") {
  // y = a + b·t at t = 0..m−1: Var(b) = s²/Σ(t − t̄)².
  const int m = 11;
  std::vector<double> J, r;
  double st = 0, stt = 0;
  for (int k = 0; k < m; ++k) {
    J.push_back(1), J.push_back(k);
    r.push_back(k % 2 ? 0.1 : -0.1);
    st += k, stt += k * k;
  }
  const std::vector<double> cov = least_squares_covariance(J, r, 2);
  const double s2 = 0.01 * m / (m - 2);
  CHECK(cov[3] == Approx(s2 / (stt - st * st / m)).epsilon(1e-12));
}

TEST_CASE("calibration: known parameters are recovered from twin logs within their uncertainty", "[calibration][heavy]") {
  const Scenario sc = load_scenario_file(source_path("data/scenarios/mixed-mode-lab.json"));
  TwinOptions o;
  o.faults.speed_error = 0.03;
  o.faults.engage_delay_s = 0.19;
  o.faults.switch_time_s = 0.37;
  o.faults.pretension_N = 540;
  o.faults.damping_N_s_per_m = 3;
  const std::uint64_t seed = GENERATE(11, 12);
  // motion-capture noise on x (0.2 mm); a quiet z (2 µm) so the micrometre transients, and
  // with them the damping, are seen
  const TwinRecording rec = record(sc, o, 24, 2e-4, 2e-6, seed);
  const CalibrationResult r = calibrate(sc, rec.poses, rec.commands);
  struct Truth {
    const char* name;
    double value, max_relative_std;
  } truth[] = {{"drive.speed_mps", sc.rig.drive.speed_mps * 1.03, 0.01},
               {"clamp.engage_delay_s", 0.19, 0.05},
               {"clamp.switch_time_s", 0.37, 0.05},
               {"cables.pretension_N", 540, 0.02},
               {"damping_N_s_per_m", 3, 0.3}};
  for (const Truth& t : truth) {
    const Estimate& e = find(r, t.name);
    INFO(t.name << ": " << e.value << " +- " << e.std_error << ", true " << t.value << " (" << e.method << ")");
    REQUIRE(e.estimated);
    CHECK(std::abs(e.value - t.value) <= 3 * e.std_error);
    CHECK(e.std_error <= t.max_relative_std * t.value);
  }
  // the calibrated rig is a valid rig document with the estimates
  const nlohmann::json doc = rig_to_json(r.rig);
  const Rig back = rig_from_json(JsonView(doc, "calibrated"));
  CHECK(back.cables.pretension_N == find(r, "cables.pretension_N").value);
  CHECK(back.drive.speed_mps == find(r, "drive.speed_mps").value);
}

TEST_CASE("calibration: without commands only the pretension and the switch time are estimated", "[calibration]") {
  const Scenario sc = load_scenario_file(source_path("data/scenarios/mixed-mode-lab.json"));
  TwinOptions o;
  o.faults.pretension_N = 640;
  const TwinRecording rec = record(sc, o, 13, 2e-4, 2e-5, 5);
  const CalibrationResult r = calibrate(sc, rec.poses, {});
  const Estimate& T = find(r, "cables.pretension_N");
  INFO(T.value << " +- " << T.std_error);
  REQUIRE(T.estimated);
  CHECK(std::abs(T.value - 640) <= 3 * T.std_error + 0.01 * 640);  // the binned trajectory adds a small bias
  CHECK(find(r, "clamp.switch_time_s").estimated);
  CHECK_FALSE(find(r, "drive.speed_mps").estimated);
  CHECK_FALSE(find(r, "damping_N_s_per_m").estimated);
}

TEST_CASE("cafes calibrate: CSV and command logs in, a valid rig out, bad logs refused", "[calibration][cli][heavy]") {
  const std::string scenario = source_path("data/scenarios/mixed-mode-lab.json");
  const Scenario sc = load_scenario_file(scenario);
  TwinOptions o;
  o.faults.speed_error = -0.02;
  const TwinRecording rec = record(sc, o, 13, 1e-4, 1e-5, 7);
  const std::string dir = temp_dir();
  std::string csv = "t_s,cafe,x_m,z_m\n", cmds;
  for (const PoseSample& p : rec.poses) {
    char line[128];
    std::snprintf(line, sizeof line, "%.4f,%s,%.6f,%.8f\n", p.t_s, p.cafe.c_str(), p.x_m, p.z_m);
    csv += line;
  }
  for (const LoggedCommand& c : rec.commands) {
    nlohmann::json j = to_json(Message{ClampMessage{c.id, c.cafe, c.clamp, c.effect_s}});
    j["sent_s"] = c.sent_s;
    cmds += j.dump() + "\n";
  }
  cmds += R"({"type": "task", "t_s": 1, "cafe": "A", "task": "t1", "event": "start"})" "\n";
  write_file(dir + "/poses.csv", csv);
  write_file(dir + "/commands.jsonl", cmds);
  const auto ok = run_cafes({"calibrate", dir + "/poses.csv", "--scenario", scenario, "--commands", dir + "/commands.jsonl",
                             "-o", dir + "/rig.json", "--report", dir + "/report.json"});
  INFO(ok.err);
  REQUIRE(ok.exit_code == 0);
  const nlohmann::json rig = nlohmann::json::parse(read_file(dir + "/rig.json"));
  CHECK(rig["format"] == "cafes.rig/1");
  CHECK(rig["drive"]["speed_mps"].get<double>() == Approx(sc.rig.drive.speed_mps * 0.98).epsilon(0.002));
  const nlohmann::json report = nlohmann::json::parse(read_file(dir + "/report.json"));
  CHECK(report["format"] == "cafes.calibration/1");

  SECTION("an unknown column") {
    write_file(dir + "/bad.csv", "t_s,cafe,x_m,z_m,y_m\n0,A,0.2,0,0\n");
    const auto r = run_cafes({"calibrate", dir + "/bad.csv", "--scenario", scenario, "-o", dir + "/out.json"});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("unknown column \"y_m\"") != std::string::npos);
    CHECK_FALSE(file_exists(dir + "/out.json"));
  }
  SECTION("an unknown key in a twin log") {
    write_file(dir + "/bad.jsonl", R"({"t_s": 0, "cafe": "A", "x_m": 0.2, "z_m": 0, "y_m": 0})" "\n");
    const auto r = run_cafes({"calibrate", dir + "/bad.jsonl", "--scenario", scenario, "-o", dir + "/out.json"});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("bad.jsonl:1: $.y_m") != std::string::npos);
    CHECK_FALSE(file_exists(dir + "/out.json"));
  }
  SECTION("a CAFE the scenario does not have") {
    write_file(dir + "/bad.csv", "t_s,cafe,x_m,z_m\n0,Z,0.2,0\n");
    const auto r = run_cafes({"calibrate", dir + "/bad.csv", "--scenario", scenario, "-o", dir + "/out.json"});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("\"Z\"") != std::string::npos);
  }
}

TEST_CASE("calibration: with the vertical fit off the kinematics are estimated and the rest says why not",
          "[calibration]") {
  const Scenario sc = load_scenario_file(source_path("data/scenarios/mixed-mode-lab.json"));
  TwinOptions o;
  o.faults.speed_error = 0.03;
  const TwinRecording rec = record(sc, o, 13, 2e-4, 2e-5, 7);
  CalibrationOptions opt;
  opt.fit_vertical = false;
  const CalibrationResult r = calibrate(sc, rec.poses, rec.commands, opt);
  CHECK(find(r, "drive.speed_mps").estimated);
  CHECK(find(r, "drive.speed_mps").value == Approx(sc.rig.drive.speed_mps * 1.03).epsilon(0.01));
  for (const char* name : {"cables.pretension_N", "damping_N_s_per_m", "midspan_stiffness_N_per_m"}) {
    const Estimate& e = find(r, name);
    INFO(name);
    CHECK_FALSE(e.estimated);
    CHECK(e.value == e.prior);
    CHECK(e.method == "not estimated (vertical fit off)");
  }
}

TEST_CASE("calibration: a fit that does not converge estimates nothing, the rig keeps its values", "[calibration]") {
  // found by fuzzing: the go-and-stop run's motion capture with a command log whose first command
  // was sent a second late and others changed; Ipopt stops at its iteration limit with the speed
  // at a fifth of the rig's and a residual of hundreds of metres
  const std::string input =
      read_file(source_path("tests/fuzz/corpus/calibration_logs/kinematic-fit-does-not-converge.txt"));
  const std::size_t cut = input.find("\n---\n");
  REQUIRE(cut != std::string::npos);
  const std::string dir = temp_dir();
  write_file(dir + "/poses.csv", input.substr(0, cut + 1));
  write_file(dir + "/commands.jsonl", input.substr(cut + 5));
  const Scenario sc = load_scenario_file(source_path("data/scenarios/paper-go-and-stop.json"));
  CalibrationOptions opt;
  opt.fit_vertical = false;
  const CalibrationResult r =
      calibrate(sc, read_pose_log(dir + "/poses.csv"), read_command_log(dir + "/commands.jsonl"), opt);
  REQUIRE(r.fits.size() == 1);
  CHECK(r.fits[0].name == "kinematics");
  CHECK(r.fits[0].status == "Maximum_Iterations_Exceeded");
  for (const char* name : {"drive.speed_mps", "clamp.engage_delay_s"}) {
    const Estimate& e = find(r, name);
    INFO(name << ": " << e.value << " (" << e.method << ")");
    CHECK_FALSE(e.estimated);
    CHECK(e.value == e.prior);
    CHECK(e.method.find("did not converge (Maximum_Iterations_Exceeded)") != std::string::npos);
  }
  CHECK(r.rig.drive.speed_mps == sc.rig.drive.speed_mps);
  CHECK(r.rig.clamp.engage_delay_s == sc.rig.clamp.engage_delay_s);
}

TEST_CASE("calibration: an estimate that would make the rig invalid is not taken, the rig keeps its value", "[calibration]") {
  // a pose log that is not of this rig: the CAFE 5 m above the anchor chord the whole time. The
  // vertical fit converges (Solve_Succeeded) with a residual of metres at a pretension beyond the
  // cables' breaking load
  const Scenario sc = load_scenario_file(source_path("data/scenarios/paper-go-and-stop.json"));
  REQUIRE(sc.rig.cables.breaking_load_N);
  std::vector<PoseSample> poses;
  for (int k = 0; k < 300; ++k) {
    for (const CafeSpec& c : sc.cafes) poses.push_back({0.02 * k, c.id, c.position_m, 5.0, std::nullopt});
  }
  const CalibrationResult r = calibrate(sc, poses, {});
  REQUIRE(r.fits.size() == 1);
  CHECK(r.fits[0].status == "Solve_Succeeded");
  CHECK(r.fits[0].rms_residual_m > 1.0);
  for (const char* name : {"cables.pretension_N", "midspan_stiffness_N_per_m"}) {
    const Estimate& e = find(r, name);
    INFO(name << ": " << e.method);
    CHECK_FALSE(e.estimated);
    CHECK(e.value == e.prior);
    CHECK(e.method.rfind("not taken", 0) == 0);
  }
  CHECK(find(r, "cables.pretension_N").method.find("breaking load") != std::string::npos);
  CHECK(r.rig.cables.pretension_N == sc.rig.cables.pretension_N);
  CHECK_NOTHROW(rig_from_json(JsonView(rig_to_json(r.rig), "calibrated")));
  // the command writes that rig and the report (before: exit 2, nothing written)
  const std::string dir = temp_dir();
  std::string csv = "t_s,cafe,x_m,z_m\n";
  for (const PoseSample& p : poses) csv += std::to_string(p.t_s) + "," + p.cafe + "," + std::to_string(p.x_m) + ",5\n";
  write_file(dir + "/poses.csv", csv);
  const auto cli = run_cafes({"calibrate", dir + "/poses.csv", "--scenario", source_path("data/scenarios/paper-go-and-stop.json"),
                              "-o", dir + "/rig.json", "--report", dir + "/report.json", "--quiet"});
  INFO(cli.err);
  CHECK(cli.exit_code == 0);
  CHECK(file_exists(dir + "/rig.json"));
  CHECK(file_exists(dir + "/report.json"));
}
