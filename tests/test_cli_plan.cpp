#include <catch2/catch.hpp>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/bound_parts.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/large_scenario.hpp"
#include "tests/support/scenario_cases.hpp"

using namespace cafes;
using cafes::test::file_exists;
using cafes::test::read_file;
using cafes::test::run_cafes;
using cafes::test::source_path;
using cafes::test::write_file;

namespace {
std::vector<std::string> bundled_scenarios() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(source_path("data/scenarios"))) {
    if (e.path().extension() == ".json") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

TEST_CASE("every bundled scenario plans to a schedule that passes verify", "[plan][cli]") {
  const std::string dir = test::temp_dir();
  const auto scenarios = bundled_scenarios();
  REQUIRE(scenarios.size() >= 4);
  for (const std::string& path : scenarios) {
    INFO(path);
    const std::string out = dir + "/schedule.json", svg = dir + "/plan.svg";
    std::filesystem::remove(out);
    std::filesystem::remove(svg);
    const auto r = run_cafes({"plan", path, "-o", out, "--svg", svg, "--time-limit", "1"});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    REQUIRE(file_exists(out));
    REQUIRE(file_exists(svg));
    CHECK(read_file(svg).rfind("<svg", 0) == 0);
    // the independent check, both through the CLI and the library
    const auto v = run_cafes({"verify", path, out});
    INFO(v.err);
    CHECK(v.exit_code == 0);
    const Scenario sc = load_scenario_file(path);
    const Schedule s = load_schedule_file(out);
    CHECK(verify_schedule(sc, s).empty());
    const auto j = nlohmann::json::parse(read_file(out));
    CHECK((j["status"] == "optimal" || j["status"] == "feasible"));
    // the written bound lies between the cheap base bound and the full strong bound (the
    // strong bound itself unless the bounds' share of the time limit ran out first, as in a
    // sanitizer build; above it only when the search proved its makespan optimal), and each
    // bound is at most this verified makespan (all written on the 1 µs time grid)
    const test::NamedBounds bounds = test::bound_parts(sc);
    REQUIRE_FALSE(bounds.empty());
    const double written_bound_s = j["lower_bound_s"].get<double>(), tolerance_s = 0.5e-6 + 1e-12;
    CHECK(written_bound_s >= bounds.front().second - tolerance_s);
    if (j["status"] != "optimal") CHECK(written_bound_s <= bounds.back().second + tolerance_s);
    CHECK(written_bound_s <= j["makespan_s"].get<double>() + tolerance_s);
    for (const auto& [name, value] : bounds) {
      INFO(name << " bound " << value);
      CHECK(value <= j["makespan_s"].get<double>() + 1e-6);
    }
    CHECK(j["cafes"].size() == sc.cafes.size());
    // the closing summary: makespan, bound and gap, one line per CAFE
    CHECK(r.err.find("makespan") != std::string::npos);
    CHECK(r.err.find("lower bound") != std::string::npos);
    CHECK(r.err.find("gap") != std::string::npos);
    for (const CafeSpec& c : sc.cafes) CHECK(r.err.find("\n  " + c.id + " ") != std::string::npos);
  }
}

TEST_CASE("the paper's synchronous back-and-forth is planned exactly", "[plan][cli]") {
  // 100 legs of 0.6 m at 0.1 m/s with 1 s pick and 1 s place each: 100 · (6 + 2) s
  const auto r = run_cafes({"plan", source_path("data/scenarios/paper-sync-back-and-forth.json"), "--quiet"});
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["makespan_s"].get<double>() == Approx(800.0).epsilon(1e-9));
  // both CAFEs switch at the same instants all along
  CHECK(j["cafes"][0]["commands"].size() == j["cafes"][1]["commands"].size());
  for (std::size_t k = 0; k < j["cafes"][0]["commands"].size(); ++k) {
    CHECK(j["cafes"][0]["commands"][k]["t_s"] == j["cafes"][1]["commands"][k]["t_s"]);
  }
}

// With --effort the search's work is counted, not timed; the time limit is only a safety stop. With a
// limit the work never reaches (even in a sanitizer build), the output depends on nothing but
// the input and the seed.
TEST_CASE("same scenario and seed give identical bytes", "[plan][cli][heavy]") {
  const std::string dir = test::temp_dir();
  for (const char* name : {"data/scenarios/mixed-mode-lab.json", "data/scenarios/greenhouse-40m.json"}) {
    INFO(name);
    std::string first_json, first_svg;
    for (int run = 0; run < 2; ++run) {
      const auto r = run_cafes({"plan", source_path(name), "-o", dir + "/s.json", "--svg", dir + "/s.svg", "--seed",
                                "7", "--effort", "0.3", "--time-limit", "300", "--quiet"});
      REQUIRE(r.exit_code == 0);
      CHECK(r.err.empty());  // --quiet
      const std::string j = read_file(dir + "/s.json"), s = read_file(dir + "/s.svg");
      if (run == 0) {
        first_json = j, first_svg = s;
      } else {
        CHECK(j == first_json);
        CHECK(s == first_svg);
      }
    }
  }
}

TEST_CASE("cafes plan writes JSON to stdout by default and reads a scenario from stdin", "[plan][cli]") {
  const auto r = run_cafes({"plan", "-", "--quiet"}, test::base_scenario().dump());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["format"] == "cafes.schedule/2");
  CHECK(j["scenario"] == "base");
}

TEST_CASE("cafes plan honours --stagger", "[plan][cli]") {
  const auto r = run_cafes(
      {"plan", source_path("data/scenarios/mixed-mode-lab.json"), "--stagger", "1.5", "--quiet"});
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  // clamp-ons (stationary → moving) of different CAFEs are simultaneous or >= 1.5 s apart
  std::vector<std::pair<double, std::string>> ons;
  for (const auto& c : j["cafes"]) {
    std::string state = "stationary";
    for (const auto& k : c["commands"]) {
      if (state == "stationary" && k["clamp"] != "stationary") ons.emplace_back(k["t_s"].get<double>(), c["id"]);
      state = k["clamp"];
    }
  }
  for (std::size_t a = 0; a < ons.size(); ++a) {
    for (std::size_t b = 0; b < ons.size(); ++b) {
      if (ons[a].second == ons[b].second) continue;
      const double dt = std::abs(ons[a].first - ons[b].first);
      CHECK((dt < 1e-6 || dt >= 1.5 - 1e-6));
    }
  }
}

TEST_CASE("cafes plan refuses every bad scenario, naming the field, writing no file", "[plan][cli][scenario]") {
  const std::string dir = test::temp_dir();
  int n = 0;
  for (const auto& c : test::bad_scenario_cases()) {
    INFO(c.name);
    nlohmann::json s = test::base_scenario();
    c.mutate(s);
    const std::string path = dir + "/bad.json", out = dir + "/out.json", svg = dir + "/out.svg";
    write_file(path, s.dump(1));
    const auto r = run_cafes({"plan", path, "-o", out, "--svg", svg});
    INFO(r.err);
    CHECK(r.exit_code == c.exit_code);
    CHECK(r.err.find(c.where) != std::string::npos);
    CHECK(r.err.find(c.reason) != std::string::npos);
    CHECK(!file_exists(out));
    CHECK(!file_exists(svg));
    CHECK(r.out.empty());
    ++n;
  }
  CHECK(n >= 25);
}

TEST_CASE("cafes plan: bad options and unreadable files exit 2", "[plan][cli]") {
  CHECK(run_cafes({"plan", "/no/such/scenario.json"}).exit_code == 2);
  CHECK(run_cafes({"plan", source_path("data/scenarios/mixed-mode-lab.json"), "--time-limit", "-1"}).exit_code == 2);
  CHECK(run_cafes({"plan", source_path("data/scenarios/mixed-mode-lab.json"), "--seed", "x"}).exit_code == 2);
  const auto r = run_cafes({"plan", "-"}, "{\"format\": \"cafes.scenario/1\", ");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("not valid JSON") != std::string::npos);
}

TEST_CASE("cafes plan --start-time ties the schedule to an absolute UTC time", "[plan][cli]") {
  const auto r = run_cafes({"plan", source_path("data/scenarios/mixed-mode-lab.json"), "--quiet", "--start-time",
                            "2025-05-01T06:00:00.25Z"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(nlohmann::json::parse(r.out)["start_time"] == "2025-05-01T06:00:00.25Z");
  const std::string dir = cafes::test::temp_dir();
  const auto bad = run_cafes({"plan", source_path("data/scenarios/mixed-mode-lab.json"), "-o", dir + "/s.json",
                              "--start-time", "2025-05-01T08:00:00+02:00"});
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--start-time") != std::string::npos);
  CHECK(bad.err.find("UTC") != std::string::npos);
  CHECK(!cafes::test::file_exists(dir + "/s.json"));
}

TEST_CASE("cafes plan refuses more CAFEs than its work limit before the search, exit 2", "[plan][cli][limits]") {
  const std::string dir = cafes::test::temp_dir(), in = dir + "/many.json", out = dir + "/schedule.json";
  write_file(in, cafes::test::large_scenario_json(1001, 1).dump());
  const auto r = run_cafes({"plan", in, "-o", out});
  INFO(r.err);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("$.cafes: 1001 CAFEs exceed the limit plan.cafes = 1000 CAFEs") != std::string::npos);
  CHECK_FALSE(file_exists(out));
}
