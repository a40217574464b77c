// Clamp kinematics and timing (paper eq. 1–2).
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "cafes/models/kinematics.hpp"

using cafes::ClampCommand;
using cafes::ClampState;
using cafes::ClampTiming;

TEST_CASE("clamp states: directions, names, cam adjacency", "[kinematics]") {
  CHECK(cafes::direction(ClampState::lower) == -1);
  CHECK(cafes::direction(ClampState::stationary) == 0);
  CHECK(cafes::direction(ClampState::upper) == 1);
  for (auto s : {ClampState::lower, ClampState::stationary, ClampState::upper}) {
    CHECK(cafes::clamp_state_from_string(cafes::to_string(s)) == s);
  }
  CHECK_FALSE(cafes::clamp_state_from_string("left").has_value());
  CHECK(cafes::is_adjacent(ClampState::lower, ClampState::stationary));
  CHECK(cafes::is_adjacent(ClampState::stationary, ClampState::upper));
  CHECK_FALSE(cafes::is_adjacent(ClampState::lower, ClampState::upper));
  CHECK_FALSE(cafes::is_adjacent(ClampState::upper, ClampState::upper));
}

TEST_CASE("strand speed is roller radius times angular speed", "[kinematics]") {
  // Paper eq. 2: ΔD = r·ω·(t_a − t_s); 15 mm roller at 7 rad/s → 0.105 m/s.
  CHECK(cafes::strand_speed_mps(0.015, 7.0) == Approx(0.105));
  CHECK_THROWS_AS(cafes::strand_speed_mps(0.0, 7.0), std::invalid_argument);
}

TEST_CASE("the DESIGN example trajectory: upper at 0 s, stationary at 2.381 s, 0.15 s delay", "[kinematics]") {
  // DESIGN §6: knots (0, 0.2), (0.15, 0.2), (2.531, 0.45) at 0.105 m/s.
  const ClampTiming timing{0.105, 0.3, 0.15};
  const std::vector<ClampCommand> cmds{{0.0, ClampState::upper}, {2.381, ClampState::stationary}};
  const auto knots = cafes::trajectory_from_commands(0.2, cmds, timing, 10.0);
  REQUIRE(knots.size() == 4);
  CHECK(knots[0].t_s == 0.0);
  CHECK(knots[0].position_m == 0.2);
  CHECK(knots[1].t_s == Approx(0.15));
  CHECK(knots[1].position_m == Approx(0.2));
  CHECK(knots[2].t_s == Approx(2.531));
  CHECK(knots[2].position_m == Approx(0.2 + 0.105 * 2.381));
  CHECK(knots[2].position_m == Approx(0.45).margin(1e-4));
  CHECK(knots[3].t_s == 10.0);
  CHECK(knots[3].position_m == Approx(knots[2].position_m));
  // Before the effect the CAFE has not moved; halfway it is halfway.
  CHECK(cafes::position_at(knots, 0.1) == Approx(0.2));
  CHECK(cafes::position_at(knots, (0.15 + 2.531) / 2) == Approx(0.2 + 0.105 * 2.381 / 2));
  CHECK(cafes::position_at(knots, -5) == 0.2);
  CHECK(cafes::position_at(knots, 50) == Approx(knots[3].position_m));
}

TEST_CASE("reversal through stationary, with engage delay", "[kinematics]") {
  const ClampTiming timing{0.1, 0.3, 0.2};
  const std::vector<ClampCommand> cmds{{1.0, ClampState::lower},
                                       {3.0, ClampState::stationary},
                                       {3.3, ClampState::upper},
                                       {5.3, ClampState::stationary}};
  CHECK(cafes::command_rule_violations(cmds, timing, 0.0).empty());
  const auto knots = cafes::trajectory_from_commands(1.0, cmds, timing, 6.0);
  // −0.1 m/s from 1.2 s to 3.2 s (−0.2 m), still 3.2–3.5 s, +0.1 m/s 3.5–5.5 s (+0.2 m).
  CHECK(cafes::position_at(knots, 3.2) == Approx(0.8));
  CHECK(cafes::position_at(knots, 3.5) == Approx(0.8));
  CHECK(cafes::position_at(knots, 5.5) == Approx(1.0));
  CHECK(cafes::position_at(knots, 6.0) == Approx(1.0));
}

TEST_CASE("on an incline the position along the cable maps to x = s·cos θ, z = s·sin θ", "[kinematics]") {
  // Paper eq. 1 with θ = 30°: 1 m along the cable is 0.866 m across and 0.5 m up.
  const double theta = 30.0 * std::numbers::pi / 180.0;
  const auto [x, z] = cafes::along_cable_to_xz(1.0, theta);
  CHECK(x == Approx(std::sqrt(3.0) / 2));
  CHECK(z == Approx(0.5));
  // A CAFE on the upper strand for 2 s at 0.105 m/s on that incline.
  const ClampTiming timing{0.105, 0.3, 0.0};
  const auto knots = cafes::trajectory_from_commands(
      0.0, {{0.0, ClampState::upper}, {2.0, ClampState::stationary}}, timing, 3.0);
  const auto [x2, z2] = cafes::along_cable_to_xz(cafes::position_at(knots, 3.0), theta);
  CHECK(x2 == Approx(0.105 * 2.0 * std::cos(theta)));
  CHECK(z2 == Approx(0.105 * 2.0 * std::sin(theta)));
}

TEST_CASE("command rule violations", "[kinematics]") {
  const ClampTiming timing{0.1, 0.3, 0.15};
  // Too close together.
  auto v = cafes::command_rule_violations({{0.0, ClampState::upper}, {0.2, ClampState::stationary}}, timing, 0.0);
  REQUIRE(v.size() == 1);
  CHECK(v[0].find("less than the switch time") != std::string::npos);
  // Lower to upper directly skips stationary.
  v = cafes::command_rule_violations({{0.0, ClampState::lower}, {1.0, ClampState::upper}}, timing, 0.0);
  REQUIRE(v.size() == 1);
  CHECK(v[0].find("stationary") != std::string::npos);
  // Repeat of the current state (starts stationary).
  v = cafes::command_rule_violations({{0.0, ClampState::stationary}}, timing, 0.0);
  REQUIRE(v.size() == 1);
  CHECK(v[0].find("repeats") != std::string::npos);
  // Before the earliest allowed time.
  v = cafes::command_rule_violations({{0.5, ClampState::upper}}, timing, 1.0);
  REQUIRE(v.size() == 1);
  CHECK(v[0].find("before the earliest") != std::string::npos);
  // Exactly the switch time apart is fine.
  CHECK(cafes::command_rule_violations({{0.0, ClampState::upper}, {0.3, ClampState::stationary}}, timing, 0.0)
            .empty());
  // Unsorted commands are a precondition failure for the trajectory.
  CHECK_THROWS_AS(cafes::trajectory_from_commands(
                      0.0, {{1.0, ClampState::upper}, {0.5, ClampState::stationary}}, timing, 2.0),
                  std::invalid_argument);
}
