// Hertz clamp force and holding margin against hand calculations.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "cafes/models/clamp_force.hpp"
#include "tests/support/sag_test_util.hpp"

TEST_CASE("Hertz force of the lab clamp", "[clamp]") {
  // Hand: F_c = 4/3·E·√R_c·δ^{3/2} with E = 2.0e7 Pa, R_c = 0.01 m, δ = 0.0005 m:
  //   √0.01 = 0.1; 0.0005^{1.5} = 0.0005·0.02236068 = 1.118034e-5;
  //   F_c = 1.333333·2.0e7·0.1·1.118034e-5 = 29.8142 N.
  CHECK(cafes::hertz_force_N(2.0e7, 0.01, 0.0005) == Approx(29.8142).epsilon(1e-5));
  // Doubling δ multiplies the force by 2^{1.5} = 2.828427.
  CHECK(cafes::hertz_force_N(2.0e7, 0.01, 0.001) == Approx(29.8142 * 2.828427).epsilon(1e-5));
  CHECK_THROWS_AS(cafes::hertz_force_N(0, 0.01, 0.001), std::invalid_argument);
}

TEST_CASE("holding margin of a 1.4 kg CAFE on the level lab rig", "[clamp]") {
  // Hand: μ·F_c = 0.8·29.8142 = 23.8514 N; needed = m·a with a = v/t_acc =
  //   0.105/0.05 = 2.1 m/s², 1.4·2.1 = 2.94 N; margin 20.9114 N; factor 8.1127.
  const cafes::Rig rig = cafes::load_rig_file(cafes::test::source_path("data/rigs/epfl-1.5m.json"));
  const cafes::HoldingCheck h = cafes::clamp_holding(rig, 1.4);
  CHECK(h.normal_force_N == Approx(29.8142).epsilon(1e-5));
  CHECK(h.holding_force_N == Approx(23.8514).epsilon(1e-5));
  CHECK(h.required_force_N == Approx(2.94).epsilon(1e-9));
  CHECK(h.margin_N == Approx(20.9114).epsilon(1e-4));
  CHECK(h.safety_factor == Approx(8.1127).epsilon(1e-4));
  CHECK(h.holds());
}

TEST_CASE("holding margin on a 30 degree incline with a payload", "[clamp]") {
  // Hand: (1.4 + 0.5)·(9.81·sin 30° + 2.1) = 1.9·(4.905 + 2.1) = 13.3095 N;
  //   margin 23.8514 − 13.3095 = 10.5419 N.
  nlohmann::json j = cafes::test::lab_rig_json();
  j["incline_deg"] = 30;
  const cafes::Rig rig = cafes::test::rig_of(j);
  const cafes::HoldingCheck h = cafes::clamp_holding(rig, 1.4, 0.5);
  CHECK(h.required_force_N == Approx(13.3095).epsilon(1e-5));
  CHECK(h.margin_N == Approx(10.5419).epsilon(1e-4));
  CHECK(h.holds());
  // A clamp pressed 10× less deforms 10^{1.5}× less force: 0.754 N holding; does not hold.
  j["clamp"]["pad_deformation_m"] = 0.0005 / 10;
  const cafes::HoldingCheck weak = cafes::clamp_holding(cafes::test::rig_of(j), 1.4, 0.5);
  CHECK(weak.holding_force_N == Approx(23.8514 / std::pow(10.0, 1.5)).epsilon(1e-4));
  CHECK_FALSE(weak.holds());
  CHECK(weak.margin_N < 0);
}
