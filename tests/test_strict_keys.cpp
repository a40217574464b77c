// No key is ever ignored: in every input format, a misspelt optional key is refused
// with exit 2, naming its JSON path and the key that was meant, and nothing is written;
// the unmodified document works, and "x-" annotations are accepted anywhere.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "tests/support/cli_util.hpp"

using nlohmann::json;
using namespace cafes::test;

namespace {

json bundled(const std::string& relative) { return json::parse(read_file(source_path(relative))); }

/// `doc` with the key at `pointer` renamed to `new_key` (same value).
json renamed(json doc, const std::string& pointer, const std::string& new_key) {
  const json::json_pointer ptr(pointer);
  json& parent = doc[ptr.parent_pointer()];
  REQUIRE(parent.contains(ptr.back()));
  parent[new_key] = parent[ptr.back()];
  parent.erase(ptr.back());
  return doc;
}

/// One input format, run through the command that reads it.
struct Format {
  std::string name;
  json doc;                                    ///< a valid document
  std::string pointer, typo;                   ///< the optional key to misspell, and how
  std::string expected_path, expected_key;     ///< in the message
  /// The command line for the document at `path`, writing to `out`.
  std::function<std::vector<std::string>(const std::string& path, const std::string& out)> args;
};

std::vector<Format> formats(const std::string& dir) {
  // The scenario in a temporary directory, with its rig given by an absolute path.
  json scenario = bundled("data/scenarios/mixed-mode-lab.json");
  scenario["rig"] = source_path("data/rigs/epfl-1.5m.json");
  write_file(dir + "/scenario.json", scenario.dump(1));
  const auto planned = run_cafes({"plan", dir + "/scenario.json", "-o", dir + "/schedule.json", "--quiet"});
  REQUIRE(planned.exit_code == 0);
  json inline_rig = scenario;
  inline_rig["rig"] = bundled("data/rigs/epfl-1.5m.json");
  const json loads = {{"format", "cafes.loads/1"},
                      {"cafes", {{{"position_m", 10}, {"mass_kg", 1.4}, {"payload_kg", 0.5}},
                                 {{"position_m", 30}, {"mass_kg", 2.4}}}}};

  const std::string rig40 = source_path("data/rigs/greenhouse-40m.json");
  const std::string sc = dir + "/scenario.json";
  auto sag = [](const std::string& p, const std::string& o) { return std::vector<std::string>{"sag", p, "--at", "0.5", "-o", o}; };
  auto plan = [](const std::string& p, const std::string& o) { return std::vector<std::string>{"plan", p, "-o", o, "--quiet"}; };
  return {
      {"rig", bundled("data/rigs/epfl-1.5m.json"), "/supports_m", "suports_m", "$.suports_m", "supports_m", sag},
      {"rig (nested object)", bundled("data/rigs/epfl-1.5m.json"), "/cables/breaking_load_N", "breaking_load",
       "$.cables.breaking_load", "breaking_load_N", sag},
      {"scenario", scenario, "/cafes/2/zone_m", "zone_mm", "$.cafes[2].zone_mm", "zone_m", plan},
      {"scenario options", scenario, "/options/seed", "sead", "$.options.sead", "seed", plan},
      {"scenario with an inline rig", inline_rig, "/rig/min_gap_m", "min_gap", "$.rig.min_gap", "min_gap_m", plan},
      {"rig file named by a scenario", bundled("data/rigs/epfl-1.5m.json"), "/clamp/engage_delay_s", "engage_delay",
       "$.clamp.engage_delay", "engage_delay_s",
       [](const std::string& p, const std::string& o) {
         json s = bundled("data/scenarios/mixed-mode-lab.json");
         s["rig"] = p;  // the document under test is the rig
         const std::string path = p + ".scenario.json";
         write_file(path, s.dump());
         return std::vector<std::string>{"plan", path, "-o", o, "--quiet"};
       }},
      {"schedule", json::parse(read_file(dir + "/schedule.json")), "/cafes/0/tasks/0/sag_m", "sag",
       "$.cafes[0].tasks[0].sag", "sag_m",
       [sc](const std::string& p, const std::string& o) { return std::vector<std::string>{"verify", sc, p, "-o", o, "--quiet"}; }},
      {"greenhouse", bundled("data/greenhouses/tunnel-4x2.json"), "/limits/min_gap_m", "min_gap_mm",
       "$.limits.min_gap_mm", "min_gap_m",
       [](const std::string& p, const std::string& o) { return std::vector<std::string>{"design", p, "-o", o, "--quiet"}; }},
      {"loads", loads, "/cafes/0/payload_kg", "payload", "$.cafes[0].payload", "payload_kg",
       [rig40](const std::string& p, const std::string& o) { return std::vector<std::string>{"sag", rig40, "--loads", p, "-o", o}; }},
  };
}

}  // namespace

TEST_CASE("a misspelt optional key in any input format exits 2 naming the key", "[strict][cli]") {
  const std::string dir = temp_dir();
  for (const Format& f : formats(dir)) {
    INFO(f.name);
    const std::string path = dir + "/doc.json", out = dir + "/out.json";
    write_file(path, f.doc.dump(1));
    const auto good = run_cafes(f.args(path, out));
    INFO(good.err);
    CHECK(good.exit_code == 0);
    CHECK(file_exists(out));
    std::filesystem::remove(out);

    write_file(path, renamed(f.doc, f.pointer, f.typo).dump(1));
    const auto bad = run_cafes(f.args(path, out));
    INFO(bad.err);
    CHECK(bad.exit_code == 2);
    CHECK(bad.err.find(path + ": " + f.expected_path + ": unknown key; did you mean \"" + f.expected_key + "\"?") !=
          std::string::npos);
    CHECK_FALSE(file_exists(out));
  }
}

TEST_CASE("every unknown key is listed, and x- annotations are accepted anywhere", "[strict][cli]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/rig.json", out = dir + "/out.json";
  json rig = bundled("data/rigs/epfl-1.5m.json");
  rig["x-note"] = "measured on 2024-05-02";
  rig["cables"]["x-supplier"] = {{"name", "any"}, {"batch", 7}};
  write_file(path, rig.dump());
  const auto annotated = run_cafes({"sag", path, "--at", "0.5", "-o", out});
  INFO(annotated.err);
  CHECK(annotated.exit_code == 0);

  rig["colour"] = "red";
  rig["drive"]["speed"] = 0.1;
  write_file(path, rig.dump());
  const auto r = run_cafes({"sag", path, "--at", "0.5", "-o", out});
  INFO(r.err);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("$.colour: unknown key (not part of the format here; prefix a key with \"x-\"") != std::string::npos);
  CHECK(r.err.find("$.drive.speed: unknown key; did you mean \"speed_mps\"?") != std::string::npos);
}

TEST_CASE("a misspelt required key is named as the likely cause of the missing one", "[strict][cli]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/rig.json";
  write_file(path, renamed(bundled("data/rigs/epfl-1.5m.json"), "/span_m", "span").dump());
  const auto r = run_cafes({"sag", path, "--at", "0.5"});
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("$.span_m: missing required field (\"span\" is given: a misspelling?)") != std::string::npos);
}

TEST_CASE("schedule events must repeat exactly the CAFEs' commands", "[strict][cli]") {
  const std::string dir = temp_dir();
  json scenario = bundled("data/scenarios/mixed-mode-lab.json");
  scenario["rig"] = source_path("data/rigs/epfl-1.5m.json");
  write_file(dir + "/scenario.json", scenario.dump(1));
  REQUIRE(run_cafes({"plan", dir + "/scenario.json", "-o", dir + "/schedule.json", "--quiet"}).exit_code == 0);
  json schedule = json::parse(read_file(dir + "/schedule.json"));
  REQUIRE(schedule["events"].size() > 3);
  json& e = schedule["events"][3];
  e["cafe"] = e["cafe"] == "A" ? "B" : "A";  // the same command, said of another CAFE
  write_file(dir + "/schedule.json", schedule.dump(1));
  const auto r = run_cafes({"verify", dir + "/scenario.json", dir + "/schedule.json"});
  INFO(r.err);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("$.events[3]: no command of CAFE") != std::string::npos);
}
