// Malformed rigs through the CLI: exit 2, the message names the JSON path, no output.
#include <catch2/catch.hpp>

#include <functional>

#include "tests/support/sag_test_util.hpp"

using nlohmann::json;

namespace {

struct BadRig {
  const char* what;
  std::function<void(json&)> edit;
  const char* path;  ///< expected in stderr
};

}  // namespace

TEST_CASE("malformed rigs are refused with the JSON path and no output file", "[rig][cli]") {
  const std::vector<BadRig> cases = {
      {"missing format", [](json& j) { j.erase("format"); }, "$.format"},
      {"wrong format", [](json& j) { j["format"] = "cafes.rig/2"; }, "$.format"},
      {"missing span", [](json& j) { j.erase("span_m"); }, "$.span_m"},
      {"negative span", [](json& j) { j["span_m"] = -1.5; }, "$.span_m"},
      {"span as text", [](json& j) { j["span_m"] = "1.5 m"; }, "$.span_m"},
      {"NaN span", [](json& j) { j["span_m"] = "NaN"; }, "$.span_m"},
      {"incline beyond 60 deg", [](json& j) { j["incline_deg"] = 75; }, "$.incline_deg"},
      {"travel reversed", [](json& j) { j["travel_m"] = {1.4, 0.1}; }, "$.travel_m"},
      {"travel outside span", [](json& j) { j["travel_m"] = {0.1, 2.0}; }, "$.travel_m"},
      {"travel of three numbers", [](json& j) { j["travel_m"] = {0.1, 0.5, 1.4}; }, "$.travel_m"},
      {"negative min gap", [](json& j) { j["min_gap_m"] = -0.01; }, "$.min_gap_m"},
      {"support outside span", [](json& j) { j["supports_m"] = {0.5, 1.5}; }, "$.supports_m[1]"},
      {"supports not increasing", [](json& j) { j["supports_m"] = {1.0, 0.5}; }, "$.supports_m[1]"},
      {"support not a number", [](json& j) { j["supports_m"] = {true}; }, "$.supports_m[0]"},
      {"missing drive", [](json& j) { j.erase("drive"); }, "$.drive"},
      {"zero speed", [](json& j) { j["drive"]["speed_mps"] = 0; }, "$.drive.speed_mps"},
      {"roller radius without angular speed",
       [](json& j) { j["drive"] = {{"roller_radius_m", 0.015}}; }, "$.drive"},
      {"fractional max_clamped", [](json& j) { j["drive"]["max_clamped"] = 1.5; }, "$.drive.max_clamped"},
      {"friction of 3", [](json& j) { j["clamp"]["friction"] = 3; }, "$.clamp.friction"},
      {"negative cam radius", [](json& j) { j["clamp"]["cam_radius_m"] = -0.01; }, "$.clamp.cam_radius_m"},
      {"negative switch time", [](json& j) { j["clamp"]["switch_time_s"] = -0.3; }, "$.clamp.switch_time_s"},
      {"zero cables", [](json& j) { j["cables"]["count"] = 0; }, "$.cables.count"},
      {"missing pretension", [](json& j) { j["cables"].erase("pretension_N"); }, "$.cables.pretension_N"},
      {"breaking load below pretension", [](json& j) { j["cables"]["breaking_load_N"] = 500; },
       "$.cables.breaking_load_N"},
      {"no stiffness and no EA",
       [](json& j) {
         j["cables"].erase("stiffness_N_per_m");
         j["cables"].erase("EA_N");
       },
       "$.cables"},
      {"negative cable mass", [](json& j) { j["cables"]["mass_per_m_kg"] = -0.01; }, "$.cables.mass_per_m_kg"},
      {"unknown sag model", [](json& j) { j["sag_model"] = "rigid"; }, "$.sag_model"},
      {"negative damping", [](json& j) { j["damping_N_s_per_m"] = -5; }, "$.damping_N_s_per_m"},
      {"cables not an object", [](json& j) { j["cables"] = json::array(); }, "$.cables"},
      {"clamp too weak for a 1.4 kg CAFE", [](json& j) { j["clamp"]["pad_deformation_m"] = 1e-6; }, "$.clamp"},
  };
  REQUIRE(cases.size() >= 15);
  const std::string dir = cafes::test::temp_dir();
  for (const BadRig& c : cases) {
    INFO(c.what);
    json j = cafes::test::lab_rig_json();
    c.edit(j);
    const std::string rig = dir + "/bad.json", out = dir + "/out.json";
    cafes::test::write_file(rig, j.dump(2));
    const auto r = cafes::test::run_cafes({"sag", rig, "--at", "0.5", "-o", out});
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(c.path) != std::string::npos);
    CHECK(r.err.find(rig) != std::string::npos);
    CHECK_FALSE(cafes::test::file_exists(out));
  }
}

TEST_CASE("a rig that is not JSON, or not an object, is refused", "[rig][cli]") {
  const std::string dir = cafes::test::temp_dir();
  const std::string rig = dir + "/broken.json", out = dir + "/out.json";
  cafes::test::write_file(rig, "{\"format\": \"cafes.rig/1\", \"span_m\": 1.5,");
  auto r = cafes::test::run_cafes({"sag", rig, "--at", "0.5", "-o", out});
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("not valid JSON") != std::string::npos);
  CHECK_FALSE(cafes::test::file_exists(out));
  cafes::test::write_file(rig, "[1, 2]");
  r = cafes::test::run_cafes({"sag", rig, "--at", "0.5", "-o", out});
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("expected an object") != std::string::npos);
  r = cafes::test::run_cafes({"sag", dir + "/missing.json", "--at", "0.5", "-o", out});
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("cannot open") != std::string::npos);
  CHECK_FALSE(cafes::test::file_exists(out));
}

TEST_CASE("a rig given inline or by a path relative to the including file", "[rig]") {
  const std::string dir = cafes::test::temp_dir();
  cafes::test::write_file(dir + "/lab.json", cafes::test::lab_rig_json().dump());
  const json inc = {{"rig", "lab.json"}};
  const cafes::Rig a = cafes::rig_from_inline_or_path(cafes::JsonView(inc, dir + "/scenario.json").at("rig"),
                                                      dir + "/scenario.json");
  CHECK(a.span_m == 1.5);
  const json inl = {{"rig", cafes::test::lab_rig_json()}};
  const cafes::Rig b = cafes::rig_from_inline_or_path(cafes::JsonView(inl, "s.json").at("rig"), "s.json");
  CHECK(b.cables.count == 6);
  const json missing = {{"rig", "nope.json"}};
  try {
    cafes::rig_from_inline_or_path(cafes::JsonView(missing, dir + "/s.json").at("rig"), dir + "/s.json");
    FAIL("expected an InputError");
  } catch (const cafes::InputError& e) {
    CHECK(e.where().find("$.rig") != std::string::npos);
  }
  // Round trip through JSON keeps every field.
  const cafes::Rig c = cafes::rig_from_json(cafes::JsonView(cafes::rig_to_json(a), "round-trip"));
  CHECK(c.span_m == a.span_m);
  CHECK(c.cables.pretension_N == a.cables.pretension_N);
  CHECK(c.clamp.engage_delay_s == a.clamp.engage_delay_s);
  CHECK(c.drive.max_clamped == a.drive.max_clamped);
}

TEST_CASE("the rig schema matches the loader", "[rig][schema]") {
  const json schema = json::parse(cafes::test::read_file(cafes::test::source_path("data/schemas/rig.schema.json")));
  CHECK(schema["$schema"] == "https://json-schema.org/draft/2020-12/schema");
  CHECK(schema["properties"]["format"]["const"] == "cafes.rig/1");
  // Every field the schema requires, the loader requires too (and names it).
  auto check_required = [&](const json& required, const std::string& parent) {
    for (const json& key : required) {
      json j = cafes::test::lab_rig_json();
      json& obj = parent.empty() ? j : j[parent];
      obj.erase(key.get<std::string>());
      const std::string path = "$." + (parent.empty() ? "" : parent + ".") + key.get<std::string>();
      INFO(path);
      try {
        cafes::rig_from_json(cafes::JsonView(j, "r.json"));
        FAIL("the loader accepted a rig without " << path);
      } catch (const cafes::InputError& e) {
        CHECK(e.where() == "r.json: " + path);
      }
    }
  };
  check_required(schema["required"], "");
  check_required(schema["properties"]["cables"]["required"], "cables");
  // Every field of the bundled rigs is described by the schema.
  for (const char* file : {"data/rigs/epfl-1.5m.json", "data/rigs/greenhouse-40m.json", "data/rigs/greenhouse-12m.json",
                           "data/rigs/line-200m.json"}) {
    const json rig = json::parse(cafes::test::read_file(cafes::test::source_path(file)));
    for (const auto& [key, value] : rig.items()) {
      INFO(file << ": " << key);
      CHECK(schema["properties"].contains(key));
      if (value.is_object()) {
        for (const auto& [sub, v] : value.items()) {
          INFO(sub);
          CHECK(schema["properties"][key]["properties"].contains(sub));
        }
      }
    }
    CHECK_NOTHROW(cafes::load_rig_file(cafes::test::source_path(file)));
  }
}
