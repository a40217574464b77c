// The stiff dynamics: the Rosenbrock stepper (models/detail/dynamics_rosenbrock.hpp) against
// the explicit Dormand–Prince integration of the same model, the line integrated bay by bay
// against the whole line as one ODE, and cable nodes with supports against the static solver.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/models/dynamics.hpp"
#include "cafes/models/kinematics.hpp"
#include "cafes/models/sag.hpp"
#include "tests/support/cli_util.hpp"

using namespace cafes;

namespace {

Rig rig_file(const std::string& name) { return load_rig_file(test::source_path("data/rigs/" + name)); }

/// Out and back around `home` (reach 0.15 m) with seeded dwells, from clamp commands.
CafeMotion shuttle(const std::string& id, double home, const Rig& rig, double t_end, std::mt19937& rng) {
  const ClampTiming timing{rig.drive.speed_mps, rig.clamp.switch_time_s, rig.clamp.engage_delay_s};
  std::uniform_real_distribution<double> dwell(0.5, 2.0), travel(0.4, 1.4);
  std::vector<ClampCommand> cmds;
  for (double t = dwell(rng);;) {
    const double d = travel(rng), back = t + d + dwell(rng);
    if (back + d + 0.5 > t_end) break;
    cmds.push_back({t, ClampState::upper});
    cmds.push_back({t + d, ClampState::stationary});
    cmds.push_back({back, ClampState::lower});
    cmds.push_back({back + d, ClampState::stationary});
    t = back + d + dwell(rng);
  }
  return CafeMotion{id, 1.4, trajectory_from_commands(home, cmds, timing, t_end), {}};
}

struct Comparison {
  double max_difference_m = 0;   ///< max over samples and CAFEs of |z_rosenbrock − z_dopri5|
  double peak_deviation_m = 0;   ///< the explicit run's peak transient |z − z_static|
  long long steps_explicit = 0, steps_implicit = 0;
};

Comparison compare(const Rig& rig, const std::vector<CafeMotion>& cafes, DynamicsOptions o, double t_end) {
  SimulationSettings s;
  s.t_end_s = t_end;
  o.integrator = Integrator::dormand_prince;
  const DynamicsModel explicit_model = make_dynamics_model(rig, cafes, o);
  o.integrator = Integrator::rosenbrock;
  const DynamicsModel implicit_model = make_dynamics_model(rig, cafes, o);
  REQUIRE_FALSE(explicit_model.implicit);
  REQUIRE(implicit_model.implicit);
  const SimulationResult a = simulate(explicit_model, s), b = simulate(implicit_model, s);
  REQUIRE(a.z_m.size() == b.z_m.size());
  Comparison c;
  for (std::size_t k = 0; k < a.z_m.size(); ++k) c.max_difference_m = std::max(c.max_difference_m, std::abs(a.z_m[k] - b.z_m[k]));
  c.peak_deviation_m = a.peak_deviation_m;
  c.steps_explicit = a.steps;
  c.steps_implicit = b.steps;
  CHECK(b.peak_deviation_m == Approx(a.peak_deviation_m).epsilon(0.02));
  CHECK(b.peak_tension_total_N == Approx(a.peak_tension_total_N).epsilon(1e-6));
  return c;
}

}  // namespace

TEST_CASE("Rosenbrock and Dormand–Prince agree on the stiff cases", "[dynamics][implicit]") {
  std::mt19937 rng(GENERATE(1u, 2u));
  SECTION("lab rig, 4 lumped cable nodes per gap") {
    Rig rig = rig_file("epfl-1.5m.json");
    rig.cables.mass_per_m_kg = 0.006;
    DynamicsOptions o;
    o.cable_nodes = 4;
    const Comparison c = compare(rig, {shuttle("A", 0.4, rig, 8, rng), shuttle("B", 1.0, rig, 8, rng)}, o, 8);
    INFO("max |dz| " << c.max_difference_m << " m, peak transient " << c.peak_deviation_m << " m, steps "
                     << c.steps_explicit << " explicit, " << c.steps_implicit << " implicit");
    // the difference is integration error: far below the transients and the micrometre
    CHECK(c.max_difference_m <= 1e-8 + 0.01 * c.peak_deviation_m);
  }
  SECTION("40 m line, supports every 8 m, CAFEs passing them") {
    const Rig rig = rig_file("greenhouse-40m.json");
    const Comparison c = compare(rig, {shuttle("A", 7.95, rig, 8, rng), shuttle("B", 16.05, rig, 8, rng),
                                       shuttle("C", 20.0, rig, 8, rng)},
                                 {}, 8);
    INFO("max |dz| " << c.max_difference_m << " m, peak transient " << c.peak_deviation_m << " m, steps "
                     << c.steps_explicit << " explicit, " << c.steps_implicit << " implicit");
    CHECK(c.max_difference_m <= 1e-8 + 0.01 * c.peak_deviation_m);
  }
}

TEST_CASE("a line with supports integrated bay by bay agrees with the whole line as one ODE", "[dynamics][implicit]") {
  // CAFEs passing supports (8, 16 m), one standing exactly on a support at the start (held
  // up by it, as the static solvers carry a load at a support), a payload changing a mass.
  const Rig rig = rig_file("greenhouse-40m.json");
  std::mt19937 rng(GENERATE(1u, 2u));
  std::vector<CafeMotion> cafes{shuttle("A", 7.95, rig, 8, rng), shuttle("B", 16.0, rig, 8, rng),
                                shuttle("C", 20.0, rig, 8, rng), shuttle("D", 31.9, rig, 8, rng)};
  cafes[2].payloads.push_back({1.0, 5.0, 0.8});
  DynamicsOptions o;
  o.split_bays = false;
  const SimulationResult whole = simulate(make_dynamics_model(rig, cafes, o));
  o.split_bays = true;
  const SimulationResult split = simulate(make_dynamics_model(rig, cafes, o));
  REQUIRE(split.z_m.size() == whole.z_m.size());
  double dz = 0, dx = 0, dT = 0;
  for (std::size_t k = 0; k < whole.z_m.size(); ++k) {
    dz = std::max(dz, std::abs(split.z_m[k] - whole.z_m[k]));
    dx = std::max(dx, std::abs(split.x_m[k] - whole.x_m[k]));
  }
  for (std::size_t k = 0; k < whole.max_tension_total_N.size(); ++k) {
    dT = std::max(dT, std::abs(split.max_tension_total_N[k] - whole.max_tension_total_N[k]));
  }
  INFO("max |dz| " << dz << " m, peak transient " << whole.peak_deviation_m << " m, steps " << whole.steps << " whole, "
                   << split.steps << " split");
  CHECK(dx <= 1e-12);
  CHECK(std::abs(whole.z_m[1]) < 1e-3);  // B on the support at t = 0 (the 1 cm chord floor)
  CHECK(std::abs(split.z_m[1]) < 1e-3);
  CHECK(dz <= 1e-8 + 0.01 * whole.peak_deviation_m);
  CHECK(dT <= 1e-6 * whole.peak_tension_total_N);
  // peaks are maxima over the probe instants (mid-step and end of each step), which differ
  // between the two integrations: they agree to that sampling, far above the tolerances
  CHECK(split.peak_tension_total_N == Approx(whole.peak_tension_total_N).epsilon(1e-4));
  REQUIRE(split.events.size() == whole.events.size());
  for (std::size_t e = 0; e < whole.events.size(); ++e) CHECK(split.events[e].window_end_s == whole.events[e].window_end_s);
  for (std::size_t i = 0; i < cafes.size(); ++i) {
    CHECK(split.cafes[i].peak_sag_m == Approx(whole.cafes[i].peak_sag_m).epsilon(1e-4));
    CHECK(split.cafes[i].peak_tension_total_N == Approx(whole.cafes[i].peak_tension_total_N).epsilon(1e-4));
  }
}

TEST_CASE("the bays integrated on several threads give the single-threaded result exactly", "[dynamics][implicit]") {
  // Twelve CAFEs over five bays of the 40 m line, several passing supports (parts of one
  // CAFE wait for each other), a payload: every output is the same bit for bit.
  const Rig rig = rig_file("greenhouse-40m.json");
  std::mt19937 rng(GENERATE(1u, 2u));
  std::vector<CafeMotion> cafes;
  for (int i = 0; i < 12; ++i) cafes.push_back(shuttle("C" + std::to_string(i), 1.0 + i * 3.2 + (i % 3 == 1 ? 0.12 : 0.0), rig, 8, rng));
  cafes[4].payloads.push_back({1.0, 5.0, 0.8});
  const DynamicsModel model = make_dynamics_model(rig, cafes);
  SimulationSettings s;
  s.record_states = true;
  s.jobs = 1;
  const SimulationResult one = simulate(model, s);
  s.jobs = GENERATE(2, 5);
  const SimulationResult many = simulate(model, s);
  CHECK(many.z_m == one.z_m);
  CHECK(many.x_m == one.x_m);
  CHECK(many.max_tension_total_N == one.max_tension_total_N);
  CHECK(many.peak_tension_total_N == one.peak_tension_total_N);
  CHECK(many.peak_deviation_m == one.peak_deviation_m);
  CHECK(many.steps == one.steps);
  CHECK(many.rhs_evaluations == one.rhs_evaluations);
  CHECK(many.restarts == one.restarts);
  REQUIRE(many.states.size() == one.states.size());
  for (std::size_t k = 0; k < one.states.size(); ++k) {
    CHECK(many.states[k].t_s == one.states[k].t_s);
    CHECK(many.states[k].zdot_mps == one.states[k].zdot_mps);
  }
  REQUIRE(many.events.size() == one.events.size());
  for (std::size_t e = 0; e < one.events.size(); ++e) {
    CHECK(many.events[e].peak_deviation_m == one.events[e].peak_deviation_m);
    CHECK(many.events[e].settling_time_s == one.events[e].settling_time_s);
  }
  for (std::size_t i = 0; i < cafes.size(); ++i) {
    CHECK(many.cafes[i].peak_sag_m == one.cafes[i].peak_sag_m);
    CHECK(many.cafes[i].peak_tension_total_N == one.cafes[i].peak_tension_total_N);
    CHECK(many.cafes[i].settling_time_s == one.cafes[i].settling_time_s);
  }
  // and the step limit still holds over all threads together
  s.max_steps = one.steps - 1;
  CHECK_THROWS_AS(simulate(model, s), SimulationLimitExceeded);
  s.max_steps = one.steps;
  CHECK(simulate(model, s).steps == one.steps);
}

TEST_CASE("cable nodes with supports: the static limit equals solve_sag within 1 %", "[dynamics][implicit]") {
  const Rig rig = rig_file("greenhouse-40m.json");  // elastic, self-weight, supports at 8, 16, 24, 32 m
  const std::vector<double> x{1.8, 7.9, 12.5, 24.2, 30.0}, mass{1.4, 1.4, 2.4, 1.4, 1.9};
  std::vector<CafeMotion> cafes;
  std::vector<PointLoad> loads;
  for (std::size_t i = 0; i < x.size(); ++i) {
    cafes.push_back(CafeMotion{"C" + std::to_string(i), mass[i], {{0.0, x[i]}}, {}});
    loads.push_back({x[i], mass[i]});
  }
  DynamicsOptions o;
  o.cable_nodes = 6;
  const DynamicsModel m = make_dynamics_model(rig, cafes, o);
  const DynamicsState st = static_equilibrium(m, x, 0.0);
  const SagResult sag = solve_sag(rig, loads);
  for (std::size_t i = 0; i < x.size(); ++i) {
    INFO("CAFE at " << x[i]);
    CHECK(-st.z_m[i] == Approx(sag.sag_m[i]).epsilon(0.01));
  }
  // and the dynamics started there stays there
  SimulationSettings s;
  s.t_end_s = 0.5;
  const SimulationResult r = simulate(m, s);
  for (std::size_t i = 0; i < x.size(); ++i) CHECK(r.z_m[(r.t_s.size() - 1) * x.size() + i] == Approx(st.z_m[i]).epsilon(1e-4));
}

TEST_CASE("the Rosenbrock integrator refuses drive compliance", "[dynamics][implicit]") {
  DynamicsOptions o;
  o.integrator = Integrator::rosenbrock;
  o.drive_compliance = true;
  CHECK_THROWS_AS(make_dynamics_model(rig_file("epfl-1.5m.json"), {CafeMotion{"A", 1.4, {{0.0, 0.5}}, {}}}, o),
                  std::invalid_argument);
}
