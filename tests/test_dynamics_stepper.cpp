// DynamicsStepper (the twin's integrator) against the batch simulate() of the same motion,
// and against the static equilibrium it must settle to after an instant jump.
#include <catch2/catch.hpp>

#include <cmath>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/models/dynamics.hpp"
#include "tests/support/cli_util.hpp"

using namespace cafes;

namespace {

Rig lab_rig() {
  const nlohmann::json j = nlohmann::json::parse(test::read_file(test::source_path("data/rigs/epfl-1.5m.json")));
  return rig_from_json(JsonView(j, "test-rig"));
}

}  // namespace

TEST_CASE("DynamicsStepper reproduces simulate() of the same motion, piece by piece", "[dynamics][stepper]") {
  // A moves right over [0.5, 3] s; B moves left over [1, 2] s and picks up 0.6 kg at 1.5 s
  // (a clamp-on and a clamp-off each, transients in z). The stepper advances at a 50 Hz
  // telemetry rate with each piece's constant velocity; simulate() samples the same grid.
  const Rig rig = lab_rig();
  const double vA = 0.1, vB = -0.05;
  CafeMotion a{"A", 1.4, {{0.0, 0.3}, {0.5, 0.3}, {3.0, 0.3 + vA * 2.5}}, {}};
  CafeMotion b{"B", 1.4, {{0.0, 1.1}, {1.0, 1.1}, {2.0, 1.1 + vB}}, {{1.5, 100.0, 0.6}}};
  const DynamicsModel model = make_dynamics_model(rig, {a, b});
  SimulationSettings settings;
  settings.t_end_s = 4.0;
  settings.dt_s = 0.02;
  const SimulationResult batch = simulate(model, settings);

  DynamicsStepper stepper(model, {0.3, 1.1}, 0.0);
  double worst_z = 0, worst_x = 0, peak_deviation = 0;
  for (std::size_t k = 1; k < batch.t_s.size(); ++k) {
    const double t0 = batch.t_s[k - 1], t1 = batch.t_s[k], mid = 0.5 * (t0 + t1);
    const std::vector<double> v{mid > 0.5 && mid < 3.0 ? vA : 0.0, mid > 1.0 && mid < 2.0 ? vB : 0.0};
    const std::vector<double> m{1.4, mid > 1.5 ? 2.0 : 1.4};
    stepper.advance(t1, v, m);
    const DynamicsState s = stepper.state();
    REQUIRE(s.t_s == Approx(t1));
    for (int i = 0; i < 2; ++i) {
      worst_z = std::max(worst_z, std::abs(s.z_m[i] - batch.z_m[k * 2 + i]));
      worst_x = std::max(worst_x, std::abs(s.x_m[i] - batch.x_m[k * 2 + i]));
    }
  }
  for (const CafeDynamics& c : batch.cafes) peak_deviation = std::max(peak_deviation, c.peak_deviation_m);
  INFO("worst |z_stepper - z_batch| " << worst_z << " m, the transients reach " << peak_deviation << " m");
  CHECK(peak_deviation > 1e-6);   // there is a transient to follow
  CHECK(worst_x < 1e-12);
  CHECK(worst_z < 1e-7);          // the integrators' tolerances (abs 1e-9, rel 1e-7), not the motion
  CHECK(stepper.steps() > 0);
}

TEST_CASE("DynamicsStepper: after an instant jump a CAFE rings down to the static equilibrium there", "[dynamics][stepper]") {
  const Rig rig = lab_rig();
  const DynamicsModel model = make_dynamics_model(rig, {CafeMotion{"A", 1.4, {{0.0, 0.4}}, {}}});
  DynamicsStepper stepper(model, {0.4}, 0.0);
  const double z_before = stepper.state().z_m[0];
  CHECK(z_before == Approx(static_equilibrium(model, {0.4}, 0.0).z_m[0]).margin(1e-12));
  stepper.set_positions({0.75});  // a knot moves it to midspan: z and ż stay
  CHECK(stepper.state().z_m[0] == Approx(z_before).margin(1e-15));
  // damping envelope exp(−c t / 2m): after 40 time constants nothing is left of the jump
  const double t_end = 40 * 2 * 1.4 / rig.damping_N_s_per_m;
  stepper.advance(t_end, {0.0}, {1.4});
  const double z_static = static_equilibrium(model, {0.75}, t_end).z_m[0];
  REQUIRE(std::abs(z_static - z_before) > 1e-4);  // the jump changes the sag
  CHECK(stepper.state().z_m[0] == Approx(z_static).margin(1e-9));
  // what is left rings at ω = √(k/m), k = 4H/S at midspan: |ż| ≤ ω·(the z margin)
  const double omega = std::sqrt(4 * rig.cables.count * rig.cables.pretension_N / rig.span_m / 1.4);
  CHECK(std::abs(stepper.state().zdot_mps[0]) <= omega * 1e-9);
}
