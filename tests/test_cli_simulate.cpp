// `cafes simulate` end to end: outputs, numbers against the static closed form, bad input.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "cafes/models/clamp_force.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/simulation.hpp"
#include "tests/support/cli_util.hpp"

using namespace cafes::test;

namespace {

std::string scenario_text() {
  return R"({"format": "cafes.scenario/1", "name": "two-on-lab",
  "rig": ")" + source_path("data/rigs/epfl-1.5m.json") + R"(",
  "cafes": [{"id": "A", "position_m": 0.3, "mass_kg": 1.4, "length_m": 0.12},
            {"id": "B", "position_m": 1.0, "mass_kg": 1.4, "length_m": 0.12}],
  "tasks": [{"id": "t1", "position_m": 0.5, "duration_s": 1, "cafe": "A"}]})";
}

/// A hand-made schedule: A moves 0.3 → 0.51 m (upper strand, 2 s), B stands still.
nlohmann::json schedule_json() {
  return nlohmann::json::parse(R"({"format": "cafes.schedule/2", "scenario": "two-on-lab", "status": "feasible",
   "makespan_s": 3.15, "drive": {"speed_mps": 0.105}, "clamp": {"switch_time_s": 0.3, "engage_delay_s": 0.15},
   "cafes": [{"id": "A", "commands": [{"t_s": 0.0, "clamp": "upper"}, {"t_s": 2.0, "clamp": "stationary"}],
              "trajectory": [{"t_s": 0, "position_m": 0.3}, {"t_s": 0.15, "position_m": 0.3},
                             {"t_s": 2.15, "position_m": 0.51}],
              "tasks": [{"task": "t1", "start_s": 2.15, "end_s": 3.15, "position_m": 0.51}]},
             {"id": "B", "trajectory": [{"t_s": 0, "position_m": 1.0}]}]})");
}

struct Files {
  std::string dir, scenario, schedule, out, csv, svg;
};

Files write_inputs(const nlohmann::json& schedule) {
  Files f;
  f.dir = temp_dir();
  f.scenario = f.dir + "/scenario.json";
  f.schedule = f.dir + "/schedule.json";
  f.out = f.dir + "/out.json";
  f.csv = f.dir + "/series.csv";
  f.svg = f.dir + "/z.svg";
  write_file(f.scenario, scenario_text());
  write_file(f.schedule, schedule.dump());
  return f;
}

}  // namespace

TEST_CASE("cafes simulate writes the summary, the series and the chart", "[cli][simulate]") {
  const Files f = write_inputs(schedule_json());
  const CliResult r = run_cafes({"simulate", f.scenario, f.schedule, "-o", f.out, "--csv", f.csv, "--svg", f.svg,
                                 "--dt", "0.05", "--tail", "1"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(read_file(f.out));
  CHECK(j["format"] == "cafes.simulation/2");
  CHECK(j["duration_s"].get<double>() == Approx(4.15));
  REQUIRE(j["cafes"].size() == 2);
  CHECK(j["cafes"][0]["id"] == "A");
  // A's peak sag is where it stops (0.51 m, B at 1.0 m): taut string with two loads
  const double H = 6 * 588.6, S = 1.5, P = 1.4 * cafes::kGravity_mps2;
  const double sag_A = (P * 0.51 * (S - 0.51) + P * 0.51 * (S - 1.0)) / (S * H);
  CHECK(j["cafes"][0]["peak_sag_m"].get<double>() == Approx(sag_A).epsilon(0.01));
  // B stands still; its static sag grows as A comes nearer, largest with A at 0.51 m. The
  // dynamic sag stays within the transient of that: static <= peak <= static + deviation.
  const double sag_B = (P * 1.0 * (S - 1.0) + P * 0.51 * (S - 1.0)) / (S * H);
  const double peak_B = j["cafes"][1]["peak_sag_m"].get<double>();
  CHECK(peak_B >= sag_B * 0.99);
  CHECK(peak_B <= sag_B * 1.01 + j["cafes"][1]["peak_deviation_m"].get<double>());
  REQUIRE(j["cafes"][0]["clamp_events"].size() == 2);
  CHECK(j["cafes"][0]["clamp_events"][0]["t_s"].get<double>() == Approx(0.15));
  CHECK(j["cafes"][0]["clamp_events"][0]["clamp"] == "upper");
  CHECK(j["cafes"][0]["clamp_events"][1]["clamp"] == "stationary");
  CHECK(j["cafes"][0].contains("settling_time_s"));
  CHECK(j["cafes"][1]["clamp_events"].empty());
  CHECK(j["cafes"][0]["peak_tension_total_N"].get<double>() > H);
  CHECK(j["clamp_on_peak_deviation_m"].get<double>() > 0);
  CHECK(j["clamp_on_peak_deviation_m"].get<double>() <= j["peak_deviation_m"].get<double>());

  const std::string csv = read_file(f.csv);
  CHECK(csv.rfind("t_s,A_x_m,A_z_m,B_x_m,B_z_m,max_tension_total_N\n", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 1 + 84);  // 0, 0.05, ..., 4.15
  const std::string svg = read_file(f.svg);
  CHECK(svg.find("<svg") != std::string::npos);
  CHECK(svg.find("class=\"event-lanes\"") != std::string::npos);  // the clamp events above the plot
}

TEST_CASE("cafes simulate with the refinements", "[cli][simulate]") {
  const Files f = write_inputs(schedule_json());
  const CliResult r = run_cafes({"simulate", f.scenario, f.schedule, "--drive-compliance", "--cable-nodes", "2",
                                 "--cable-mass-per-m", "0.01", "--tail", "0.5"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["model"]["drive_compliance"] == true);
  CHECK(j["model"]["cable_nodes"] == 2);
  // the clamp-on overshoot of the strand speed
  CHECK(j["cafes"][0]["peak_speed_mps"].get<double>() > 0.105 * 1.2);
  CHECK(j["cafes"][0]["peak_position_error_m"].get<double>() > 0);
}

TEST_CASE("cafes simulate rejects bad input with the path, exit 2 and no output", "[cli][simulate]") {
  auto expect_error = [](const nlohmann::json& schedule, const std::vector<std::string>& extra, const std::string& needle) {
    const Files f = write_inputs(schedule);
    std::vector<std::string> args{"simulate", f.scenario, f.schedule, "-o", f.out, "--csv", f.csv};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliResult r = run_cafes(args);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(needle) != std::string::npos);
    CHECK_FALSE(file_exists(f.out));
    CHECK_FALSE(file_exists(f.csv));
  };
  nlohmann::json s = schedule_json();
  s["cafes"][0]["trajectory"][2]["position_m"] = 1.6;
  expect_error(s, {}, "$.cafes[0].trajectory[2].position_m");
  s = schedule_json();
  s["cafes"][1]["id"] = "Z";
  expect_error(s, {}, "$.cafes[1].id");
  s = schedule_json();
  s["cafes"][0]["trajectory"][2]["t_s"] = 0.5;  // faster than the strand
  expect_error(s, {}, "faster than the strand speed");
  s = schedule_json();
  s["cafes"][0]["trajectory"][2]["position_m"] = 1.1;  // A passes B
  s["cafes"][0]["trajectory"][2]["t_s"] = 10;
  expect_error(s, {}, "cross");
  s = schedule_json();
  s["makespan_s"] = "long";
  expect_error(s, {}, "$.makespan_s");
  expect_error(schedule_json(), {"--dt", "0"}, "--dt");
  expect_error(schedule_json(), {"--cable-nodes", "3"}, "--cable-nodes");
}

TEST_CASE("cafes simulate work limits: option ranges, duration and samples are refused before the work", "[cli][simulate][limits]") {
  const auto expect_limit = [](const nlohmann::json& schedule, const std::vector<std::string>& extra, const std::string& needle) {
    const Files f = write_inputs(schedule);
    std::vector<std::string> args{"simulate", f.scenario, f.schedule, "-o", f.out};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliResult r = run_cafes(args);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(needle) != std::string::npos);
    CHECK_FALSE(file_exists(f.out));
  };
  expect_limit(schedule_json(), {"--dt", "1e-300"}, "--dt: must be in [0.0001, 3600] s");
  expect_limit(schedule_json(), {"--tail", "1e9"}, "--tail: must be in [0, 86400] s");
  expect_limit(schedule_json(), {"--tail", "86400", "--dt", "0.0001"}, "samples, above the limit of 10000000");
  nlohmann::json s = schedule_json();
  s["cafes"][1]["trajectory"].push_back({{"t_s", 9.2e18}, {"position_m", 1.0}});
  expect_limit(s, {}, "above the limit of 1e+06 s");
}

TEST_CASE("a long idle tail gives the same transients as a short one", "[cli][simulate][limits]") {
  // The static reference of an idle stretch is one interval: the figures of the motion
  // (which ends at 2.15 s) must not depend on how long the run goes on afterwards.
  const Files f = write_inputs(schedule_json());
  const CliResult a = run_cafes({"simulate", f.scenario, f.schedule, "-o", f.out, "--tail", "3"});
  REQUIRE(a.exit_code == 0);
  const nlohmann::json short_run = nlohmann::json::parse(read_file(f.out));
  const CliResult b = run_cafes({"simulate", f.scenario, f.schedule, "-o", f.out, "--tail", "3000", "--dt", "0.1"});
  REQUIRE(b.exit_code == 0);
  const nlohmann::json long_run = nlohmann::json::parse(read_file(f.out));
  CHECK(long_run["duration_s"].get<double>() == Approx(3003.15));
  for (int i = 0; i < 2; ++i) {
    CHECK(long_run["cafes"][i]["peak_sag_m"].get<double>() == Approx(short_run["cafes"][i]["peak_sag_m"].get<double>()).epsilon(1e-6));
    CHECK(long_run["cafes"][i]["peak_deviation_m"].get<double>() ==
          Approx(short_run["cafes"][i]["peak_deviation_m"].get<double>()).epsilon(1e-3));
  }
}

TEST_CASE("the library's simulate(): the caller's stop is polled, and the result keeps no copy of it", "[simulate]") {
  using namespace cafes;
  const Scenario sc = load_scenario_file(test::source_path("data/scenarios/paper-go-and-stop.json"));
  PlanOptions po;
  po.effort = 0.01;
  const Schedule schedule = build_schedule(sc, plan(sc, po));
  ScheduleSimulationOptions o;
  int polls = 0;
  o.terminate = [&] { return ++polls < 0; };  // never stops
  const ScheduleSimulation sim = simulate(sc, schedule, o);
  CHECK(polls > 0);
  CHECK_FALSE(sim.options.terminate);
  CHECK(sim.options.dt_s == o.dt_s);
}
