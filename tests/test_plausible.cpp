// Plausibility warnings: valid but implausible values are reported with their path and
// the likely unit slip, without stopping; --strict makes them exit-2 errors.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/core/plausible.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/sag_test_util.hpp"

using namespace cafes;
using nlohmann::json;

namespace {

/// Collects the warnings issued while alive.
struct Warnings {
  std::vector<std::string> seen;
  Warnings() {
    set_warning_handler([this](const std::string& where, const std::string& m) { seen.push_back(where + ": " + m); });
  }
  ~Warnings() {
    set_warning_handler({});
    set_strict(false);
  }
};

}  // namespace

TEST_CASE("a value outside its plausible range gets the likely unit slip", "[plausible]") {
  Warnings w;
  check_plausible(13, {1e-4, 1, "m"}, "--max-sag");
  check_plausible(105, {1e-3, 10, "m/s"}, "$.drive.speed_mps");
  check_plausible(0.5, {1, 1e5, "N"}, "$.cables.pretension_N");
  check_plausible(1400, {0.05, 100, "kg"}, "$.cafes[0].mass_kg");
  check_plausible(0.013, {1e-4, 1, "m"}, "--max-sag");  // plausible: nothing
  check_plausible(-3, {0, 1000, "kg"}, "$.payload_kg", "a payload cannot be negative");
  CHECK(w.seen == std::vector<std::string>{
                      "--max-sag: 13 m is implausible (expected 0.0001 to 1 m): did you mean 13 mm = 0.013?",
                      "$.drive.speed_mps: 105 m/s is implausible (expected 0.001 to 10 m/s): did you mean 105 mm/s = 0.105?",
                      "$.cables.pretension_N: 0.5 N is implausible (expected 1 to 100000 N): did you mean 0.5 kN = 500?",
                      "$.cafes[0].mass_kg: 1400 kg is implausible (expected 0.05 to 100 kg): did you mean 1400 g = 1.4?",
                      "$.payload_kg: -3 kg is implausible (expected 0 to 1000 kg): a payload cannot be negative",
                  });
}

TEST_CASE("strict mode turns a plausibility warning into an InputError", "[plausible]") {
  Warnings w;
  set_strict(true);
  CHECK_THROWS_AS(check_plausible(20, {1e-4, 1, "m"}, "$.limits.max_sag_m"), InputError);
  CHECK_NOTHROW(check_plausible(0.02, {1e-4, 1, "m"}, "$.limits.max_sag_m"));
  CHECK(w.seen.empty());
}

TEST_CASE("loaders warn about implausible rig and greenhouse values with their JSON path", "[plausible]") {
  Warnings w;
  json rig = test::lab_rig_json();
  rig["cables"]["pretension_N"] = 0.5;
  rig["drive"]["speed_mps"] = 12;
  rig["cables"]["breaking_load_N"] = 7000;
  test::rig_of(rig);
  CHECK(w.seen == std::vector<std::string>{
                      "test-rig: $.drive.speed_mps: 12 m/s is implausible (expected 0.001 to 10 m/s): did you mean 12 "
                      "mm/s = 0.012?",
                      "test-rig: $.cables.pretension_N: 0.5 N is implausible (expected 1 to 100000 N): did you mean "
                      "0.5 kN = 500?",
                  });
  w.seen.clear();
  json house = json::parse(test::read_file(test::source_path("data/greenhouses/tunnel-4x2.json")));
  house["limits"]["max_sag_m"] = 20;
  greenhouse_from_json(JsonView(house, "gh.json"));
  CHECK(w.seen == std::vector<std::string>{"gh.json: $.limits.max_sag_m: 20 m is implausible (expected 0.0001 to 1 m): "
                                           "did you mean 20 mm = 0.02?"});
}

TEST_CASE("cafes --strict: a warning without, exit 2 with", "[plausible][cli]") {
  const std::string rig = test::source_path("data/rigs/epfl-1.5m.json");
  const auto warned = test::run_cafes({"scale", rig, "--max-sag", "13", "--spans", "2", "--cafes", "1", "-o", "/dev/null"});
  CHECK(warned.exit_code == 0);
  CHECK(warned.err.find("warning: --max-sag: 13 m is implausible (expected 0.0001 to 1 m): did you mean 13 mm = 0.013?") !=
        std::string::npos);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--strict", "scale", rig, "--max-sag", "13"},
        std::vector<std::string>{"scale", rig, "--max-sag", "13", "--strict"}}) {
    const auto strict = test::run_cafes(args);
    CHECK(strict.exit_code == 2);
    CHECK(strict.err.find("error: --max-sag: 13 m is implausible") != std::string::npos);
    CHECK(strict.out.empty());
  }
}
