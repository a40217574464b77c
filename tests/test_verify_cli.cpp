#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "cafes/planner/motion/schedule.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/scenario_cases.hpp"
#include "tests/support/schedule_fixture.hpp"

using namespace cafes;
using cafes::test::file_exists;
using cafes::test::run_cafes;
using cafes::test::write_file;

namespace {
struct Files {
  std::string dir, scenario, schedule;
};

Files write_fixture(const nlohmann::json& schedule_doc) {
  Files f;
  f.dir = test::temp_dir();
  f.scenario = f.dir + "/scenario.json";
  f.schedule = f.dir + "/schedule.json";
  write_file(f.scenario, test::fixture_scenario_json().dump(1));
  write_file(f.schedule, schedule_doc.dump(1));
  return f;
}

nlohmann::json fixture_schedule() {
  const Scenario sc = test::fixture_scenario();
  return schedule_to_json(build_schedule(sc, test::fixture_plan(sc)));
}
}  // namespace

TEST_CASE("cafes verify accepts a valid schedule (exit 0)", "[verify][cli]") {
  const Files f = write_fixture(fixture_schedule());
  const auto r = run_cafes({"verify", f.scenario, f.schedule, "-o", f.dir + "/report.json"});
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.err.find("valid") != std::string::npos);
  const auto report = nlohmann::json::parse(test::read_file(f.dir + "/report.json"));
  CHECK(report["format"] == "cafes.verification/1");
  CHECK(report["valid"] == true);
  CHECK(report["violations"].empty());
}

TEST_CASE("cafes verify lists the violations of a hand-broken schedule (exit 1)", "[verify][cli]") {
  nlohmann::json j = fixture_schedule();
  j["makespan_s"] = j["makespan_s"].get<double>() + 2.0;              // makespan wrong
  j["cafes"][0]["tasks"][0]["end_s"] = j["cafes"][0]["tasks"][0]["start_s"].get<double>() + 1.0;  // v1 too short
  j["cafes"][1]["commands"][0]["clamp"] = "lower";                    // B runs the wrong way
  j["cafes"][1]["commands"][0]["direction"] = -1;                      // (consistently: a hand edit)
  j.erase("events");
  const Files f = write_fixture(j);
  const auto r = run_cafes({"verify", f.scenario, f.schedule, "-o", "-"});
  INFO(r.err);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("makespan") != std::string::npos);
  CHECK(r.err.find("duration  CAFE A  task v1") != std::string::npos);
  CHECK(r.err.find("trajectory  CAFE B") != std::string::npos);
  const auto report = nlohmann::json::parse(r.out);
  CHECK(report["valid"] == false);
  CHECK(report["violations"].size() >= 3);
}

TEST_CASE("cafes verify refuses a malformed schedule (exit 2, naming the path)", "[verify][cli]") {
  nlohmann::json j = fixture_schedule();
  j["cafes"][0]["commands"][1].erase("t_s");
  const Files f = write_fixture(j);
  const auto r = run_cafes({"verify", f.scenario, f.schedule, "-o", f.dir + "/report.json"});
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("$.cafes[0].commands[1].t_s") != std::string::npos);
  CHECK(!file_exists(f.dir + "/report.json"));
}

TEST_CASE("cafes verify refuses every bad scenario with its path (exit 2 or 1), writing nothing",
          "[verify][cli][scenario]") {
  const Files f = write_fixture(fixture_schedule());
  for (const auto& c : test::bad_scenario_cases()) {
    INFO(c.name);
    nlohmann::json s = test::base_scenario();
    c.mutate(s);
    const std::string path = f.dir + "/bad.json";
    write_file(path, s.dump(1));
    const std::string out = f.dir + "/report.json";
    const auto r = run_cafes({"verify", path, f.schedule, "-o", out});
    INFO(r.err);
    CHECK(r.exit_code == c.exit_code);
    CHECK(r.err.find(c.where) != std::string::npos);
    CHECK(r.err.find(c.reason) != std::string::npos);
    CHECK(!file_exists(out));
  }
}
