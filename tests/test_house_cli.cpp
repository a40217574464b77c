// `cafes plan-house` as a user runs it: the bundled example, exit codes, the SVG, bad
// input refused with the JSON path and nothing written.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "tests/support/cli_util.hpp"

using cafes::test::file_exists;
using cafes::test::read_file;
using cafes::test::run_cafes;
using cafes::test::source_path;
using cafes::test::temp_dir;
using cafes::test::write_file;
using nlohmann::json;

namespace {

/// A small day on the tunnel house: its design (made here) and a few tasks.
json tunnel_day(const std::string& dir) {
  const auto d = run_cafes({"design", source_path("data/greenhouses/tunnel-4x2.json"), "-o", dir + "/design.json",
                            "--quiet"});
  REQUIRE(d.exit_code == 0);
  json day = {{"format", "cafes.house-tasks/1"},
              {"name", "tunnel-day"},
              {"greenhouse", source_path("data/greenhouses/tunnel-4x2.json")},
              {"design", "design.json"},
              {"tasks", json::array()},
              {"options", {{"effort", 0.2}}}};
  for (int k = 0; k < 12; ++k) {
    day["tasks"].push_back({{"id", "t" + std::to_string(k)}, {"x_m", 0.5 + 0.25 * k}, {"y_m", 1.2}, {"duration_s", 20}});
  }
  day["tasks"][3]["crew"] = 2;
  day["tasks"][3]["separation_m"] = 0.3;
  day["tasks"][5]["release_s"] = 30;
  day["tasks"][5]["due_s"] = 400;
  return day;
}

}  // namespace

TEST_CASE("cafes plan-house: a complete day is exit 0, with the document and the plan view", "[house][cli]") {
  const std::string dir = temp_dir();
  write_file(dir + "/day.json", tunnel_day(dir).dump());
  const auto r = run_cafes({"plan-house", dir + "/day.json", "-o", dir + "/out.json", "--svg", dir + "/out.svg",
                            "--jobs", "2", "--time-limit", "20"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json out = json::parse(read_file(dir + "/out.json"));
  CHECK(out["format"] == "cafes.house-schedule/1");
  CHECK(out["status"] == "complete");
  CHECK(out["tasks"]["planned"] == 12);
  CHECK(out["options"]["time_limit_s"] == 20);
  REQUIRE(out["lines"].size() == 1);
  CHECK(out["lines"][0]["schedule"]["format"] == "cafes.schedule/2");
  CHECK(out["lines"][0]["scenario"]["format"] == "cafes.scenario/1");
  CHECK(r.err.find("house makespan") != std::string::npos);
  const std::string svg = read_file(dir + "/out.svg");
  CHECK(svg.find("<svg") != std::string::npos);
  CHECK(svg.find("line 0: 2 CAFEs, 12 tasks") != std::string::npos);
}

TEST_CASE("cafes plan-house: an unreachable task is exit 1, listed, and the rest is written", "[house][cli]") {
  const std::string dir = temp_dir();
  json day = tunnel_day(dir);
  day["tasks"].push_back({{"id", "far"}, {"x_m", 2}, {"y_m", 2.3}, {"duration_s", 10}});
  write_file(dir + "/day.json", day.dump());
  const auto r = run_cafes({"plan-house", dir + "/day.json", "-o", dir + "/out.json"});
  CHECK(r.exit_code == 1);
  const json out = json::parse(read_file(dir + "/out.json"));
  CHECK(out["status"] == "incomplete");
  REQUIRE(out["unassigned"].size() == 1);
  CHECK(out["unassigned"][0]["task"] == "far");
  CHECK(out["unassigned"][0]["reason"].get<std::string>().find("out of reach") != std::string::npos);
  CHECK(out["tasks"]["planned"] == 12);
}

TEST_CASE("cafes plan-house: bad input is exit 2 with the JSON path, nothing written", "[house][cli]") {
  const std::string dir = temp_dir();
  struct Bad {
    const char* what;
    std::function<void(json&)> mutate;
    const char* path;
  };
  const std::vector<Bad> cases = {
      {"duplicate id", [](json& d) { d["tasks"][1]["id"] = "t0"; }, "$.tasks[1].id"},
      {"plant outside the house", [](json& d) { d["tasks"][2]["y_m"] = 9; }, "$.tasks[2].y_m"},
      {"separation the bodies cannot take", [](json& d) { d["tasks"][3]["separation_m"] = 0.05; },
       "$.tasks[3].separation_m"},
      {"a separation without a crew", [](json& d) { d["tasks"][4]["separation_m"] = 0.3; }, "$.tasks[4].separation_m"},
      {"due before release + duration", [](json& d) { d["tasks"][5]["due_s"] = 40; }, "$.tasks[5].due_s"},
      {"a payload the lines were not designed for", [](json& d) { d["tasks"][6]["payload_kg"] = 0.5; },
       "$.tasks[6].payload_kg"},
      {"a design for another greenhouse",
       [](json& d) {
         d["greenhouse"] = source_path("data/greenhouses/venlo-50x12.json");
       },
       "$.design"},
      {"wrong format", [](json& d) { d["format"] = "cafes.house-tasks/9"; }, "$.format"},
  };
  const json good = tunnel_day(dir);
  for (const Bad& b : cases) {
    INFO(b.what);
    json day = good;
    b.mutate(day);
    write_file(dir + "/bad.json", day.dump());
    const auto r = run_cafes({"plan-house", dir + "/bad.json", "-o", dir + "/never.json", "--svg", dir + "/never.svg"});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(b.path) != std::string::npos);
    CHECK_FALSE(file_exists(dir + "/never.json"));
    CHECK_FALSE(file_exists(dir + "/never.svg"));
  }
  const auto jobs = run_cafes({"plan-house", dir + "/bad.json", "--jobs", "0"});
  CHECK(jobs.exit_code == 2);
}
