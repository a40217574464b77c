#pragma once
// Bad-scenario cases shared by the loader tests and the CLI tests: a valid base
// scenario and mutations, each breaking one rule of the scenario loader (docs/formats.md).
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/cli_util.hpp"

namespace cafes::test {

/// A valid scenario on the lab rig (inline), three CAFEs, every task kind.
inline nlohmann::json base_scenario() {
  nlohmann::json rig = nlohmann::json::parse(read_file(source_path("data/rigs/epfl-1.5m.json")));
  return {
      {"format", "cafes.scenario/1"},
      {"name", "base"},
      {"rig", rig},
      {"cafes",
       {{{"id", "A"}, {"position_m", 0.2}, {"mass_kg", 1.4}, {"length_m", 0.12}},
        {{"id", "B"}, {"position_m", 0.5}, {"mass_kg", 1.4}, {"length_m", 0.12}},
        {{"id", "C"}, {"position_m", 1.0}, {"mass_kg", 1.4}, {"length_m", 0.12}, {"zone_m", {0.8, 1.4}}}}},
      {"tasks",
       {{{"id", "t0"}, {"position_m", 0.4}, {"duration_s", 4}, {"cafe", "A"}},
        {{"id", "t1"}, {"position_m", 0.7}, {"duration_s", 3}, {"after", {"t0"}}},
        {{"id", "t2"}, {"position_m", 0.6}, {"duration_s", 5}, {"cafes", {"A", "B"}}, {"separation_m", 0.3}},
        {{"id", "t3"},
         {"kind", "carry"},
         {"cafes", 2},
         {"position_m", 0.4},
         {"to_m", 0.7},
         {"separation_m", 0.3},
         {"duration_s", 2},
         {"payload_kg", 0.3}},
        {{"id", "t4"},
         {"kind", "mirror"},
         {"cafes", {"A", "B"}},
         {"center_m", 0.5},
         {"from_separation_m", 0.2},
         {"to_separation_m", 0.5}},
        {{"id", "t5"}, {"position_m", 1.2}, {"duration_s", 2}, {"due_s", 300}}}},
      {"options", {{"time_limit_s", 1}, {"seed", 3}}}};
}

struct BadScenarioCase {
  std::string name;
  std::function<void(nlohmann::json&)> mutate;
  int exit_code;           ///< 2 bad input, 1 infeasible
  std::string where;       ///< JSON path the message must name ("" for file-level errors)
  std::string reason;      ///< a word of the reason the message must contain
};

inline std::vector<BadScenarioCase> bad_scenario_cases() {
  using J = nlohmann::json;
  return {
      {"missing format", [](J& j) { j.erase("format"); }, 2, "$.format", "missing"},
      {"bad format string", [](J& j) { j["format"] = "cafes.scenario/2"; }, 2, "$.format", "cafes.scenario/1"},
      {"missing rig", [](J& j) { j.erase("rig"); }, 2, "$.rig", "missing"},
      {"rig file not found", [](J& j) { j["rig"] = "no-such-rig.json"; }, 2, "$.rig", "rig file"},
      {"zero drive speed", [](J& j) { j["rig"]["drive"]["speed_mps"] = 0; }, 2, "$.rig.drive.speed_mps", "> 0"},
      {"no CAFEs", [](J& j) { j["cafes"] = J::array(); }, 2, "$.cafes", "at least one"},
      {"CAFE without id", [](J& j) { j["cafes"][0].erase("id"); }, 2, "$.cafes[0].id", "missing"},
      {"duplicate CAFE id", [](J& j) { j["cafes"][1]["id"] = "A"; }, 2, "$.cafes[1].id", "duplicate"},
      {"negative mass", [](J& j) { j["cafes"][0]["mass_kg"] = -1.4; }, 2, "$.cafes[0].mass_kg", "> 0"},
      {"position of wrong type", [](J& j) { j["cafes"][0]["position_m"] = "0.2"; }, 2, "$.cafes[0].position_m",
       "expected a number"},
      {"NaN position", [](J& j) { j["cafes"][2]["position_m"] = "NaN"; }, 2, "$.cafes[2].position_m", "finite"},
      {"start outside travel", [](J& j) { j["cafes"][0]["position_m"] = 0.05; }, 2, "$.cafes[0].position_m",
       "travel range"},
      {"start outside zone", [](J& j) { j["cafes"][2]["position_m"] = 0.75; }, 2, "$.cafes[2].position_m", "zone"},
      {"overlapping starts", [](J& j) { j["cafes"][1]["position_m"] = 0.3; }, 2, "$.cafes[1].position_m",
       "overlap"},
      {"zone min above max", [](J& j) { j["cafes"][2]["zone_m"] = {1.4, 0.8}; }, 2, "$.cafes[2].zone_m", "below"},
      {"negative ready time", [](J& j) { j["cafes"][0]["ready_s"] = -1; }, 2, "$.cafes[0].ready_s", ">= 0"},
      {"missing tasks", [](J& j) { j.erase("tasks"); }, 2, "$.tasks", "missing"},
      {"tasks not an array", [](J& j) { j["tasks"] = J::object(); }, 2, "$.tasks", "array"},
      {"task without duration", [](J& j) { j["tasks"][0].erase("duration_s"); }, 2, "$.tasks[0].duration_s",
       "missing"},
      {"negative duration", [](J& j) { j["tasks"][1]["duration_s"] = -3; }, 2, "$.tasks[1].duration_s", ">= 0"},
      {"duplicate task id", [](J& j) { j["tasks"][1]["id"] = "t0"; }, 2, "$.tasks[1].id", "duplicate"},
      {"unknown CAFE", [](J& j) { j["tasks"][0]["cafe"] = "Z"; }, 2, "$.tasks[0].cafe", "unknown CAFE"},
      {"unknown CAFE in a crew", [](J& j) { j["tasks"][2]["cafes"] = {"A", "Q"}; }, 2, "$.tasks[2].cafes[1]",
       "unknown CAFE"},
      {"both cafe and cafes", [](J& j) { j["tasks"][0]["cafes"] = 1; }, 2, "$.tasks[0]", "not both"},
      {"unknown task in after", [](J& j) { j["tasks"][1]["after"] = {"nope"}; }, 2, "$.tasks[1].after[0]",
       "unknown task"},
      {"cyclic after", [](J& j) { j["tasks"][0]["after"] = {"t1"}; }, 2, ".after", "cyclic"},
      {"task outside travel", [](J& j) { j["tasks"][1]["position_m"] = 1.45; }, 2, "$.tasks[1].position_m",
       "travel range"},
      {"task outside every eligible zone", [](J& j) { j["tasks"][5]["cafe"] = "A", j["cafes"][0]["zone_m"] = {0.1, 0.6}; },
       2, "$.tasks[5].position_m", "eligible zone"},
      {"separation below the bodies", [](J& j) { j["tasks"][2]["separation_m"] = 0.1; }, 2,
       "$.tasks[2].separation_m", "bodies"},
      {"missing separation for a crew", [](J& j) { j["tasks"][2].erase("separation_m"); }, 2,
       "$.tasks[2].separation_m", "missing"},
      {"crew span beyond travel", [](J& j) { j["tasks"][2]["position_m"] = 0.2; }, 2, "$.tasks[2].position_m",
       "spans"},
      {"due before release + duration", [](J& j) { j["tasks"][0]["release_s"] = 10, j["tasks"][0]["due_s"] = 12; },
       2, "$.tasks[0].due_s", "cannot be met"},
      {"due below the reach bound", [](J& j) { j["tasks"][5]["due_s"] = 3; }, 2, "$.tasks[5].due_s", "nearest"},
      {"crew bigger than the CAFEs", [](J& j) { j["tasks"][3]["cafes"] = 4; }, 2, "$.tasks[3].cafes",
       "only 3"},
      {"carry without to_m", [](J& j) { j["tasks"][3].erase("to_m"); }, 2, "$.tasks[3].to_m", "missing"},
      {"mirror with three CAFEs", [](J& j) { j["tasks"][4]["cafes"] = {"A", "B", "C"}; }, 2, "$.tasks[4].cafes",
       "exactly 2"},
      {"unknown kind", [](J& j) { j["tasks"][0]["kind"] = "dance"; }, 2, "$.tasks[0].kind", "unknown task kind"},
      {"clamp cannot hold the payload", [](J& j) { j["tasks"][3]["payload_kg"] = 40; }, 2,
       "$.tasks[3].payload_kg", "cannot hold"},
      {"a payload no clamp can hold, on a visit", [](J& j) { j["tasks"][5]["payload_kg"] = 1e308; }, 2,
       "$.tasks[5].payload_kg", "cannot hold"},
      {"clamp cannot hold the CAFE", [](J& j) { j["cafes"][1]["mass_kg"] = 30; }, 2, "$.cafes[1].mass_kg",
       "cannot hold"},
      {"crew members not neighbours", [](J& j) { j["tasks"][2]["cafes"] = {"A", "C"}; }, 2, "$.tasks[2].cafes",
       "neighbours"},
      {"negative seed", [](J& j) { j["options"]["seed"] = -1; }, 2, "$.options.seed", "integer"},
      {"mirror with a dwell", [](J& j) { j["tasks"][4]["duration_s"] = 4; }, 2, "$.tasks[4].duration_s", "mirror"},
      // well-formed but impossible: exit 1
      {"precedence chain overruns a due time",
       [](J& j) { j["tasks"][1]["due_s"] = 9, j["tasks"][0]["duration_s"] = 8; }, 1, "", "due time"},
      {"carry crew larger than the drive capacity", [](J& j) { j["rig"]["drive"]["max_clamped"] = 1; }, 1, "",
       "max_clamped"},
      {"task hemmed in by the other CAFEs",
       [](J& j) { j["tasks"][0]["position_m"] = 1.35, j["tasks"][0]["cafe"] = "B"; }, 1, "", "reach"},
  };
}

}  // namespace cafes::test
