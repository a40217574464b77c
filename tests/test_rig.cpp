#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/models/rig.hpp"
#include "tests/support/cli_util.hpp"

using cafes::test::source_path;

TEST_CASE("the lab rig loads with the paper's values", "[rig]") {
  const cafes::Rig rig = cafes::load_rig_file(source_path("data/rigs/epfl-1.5m.json"));
  CHECK(rig.span_m == 1.5);
  CHECK(rig.cables.count == 6);
  CHECK(rig.cables.pretension_N == Approx(60 * 9.81));
  CHECK(rig.paper_stiffness_N_per_m() == 18148.5);
  CHECK(rig.drive.speed_mps == 0.105);
  CHECK(rig.drive.max_clamped == 4);
  CHECK(rig.clamp.switch_time_s == 0.3);
  CHECK(rig.sag_model == cafes::SagModel::paper);
  // EA derived from k over the span when not given (3 mm cable: 18148.5 N/m * 1.5 m)
  CHECK(rig.axial_stiffness_N() == Approx(27222.75));
}

TEST_CASE("roller radius and angular speed give the strand speed", "[rig]") {
  nlohmann::json j = nlohmann::json::parse(cafes::test::read_file(source_path("data/rigs/epfl-1.5m.json")));
  j["drive"] = {{"roller_radius_m", 0.015}, {"roller_speed_rad_s", 7.0}};
  const cafes::Rig rig = cafes::rig_from_json(cafes::JsonView(j, "inline"));
  CHECK(rig.drive.speed_mps == Approx(0.105));
}
