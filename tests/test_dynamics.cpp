// The dynamic model against closed forms: static limit, small-oscillation frequency,
// energy conservation, damping decay, settling, drive compliance, clamp-on transients.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include "cafes/core/cancel.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/models/dynamics.hpp"
#include "cafes/models/sag.hpp"
#include "tests/support/cli_util.hpp"

using namespace cafes;

namespace {

nlohmann::json lab_json() {
  return nlohmann::json::parse(test::read_file(test::source_path("data/rigs/epfl-1.5m.json")));
}

Rig rig_of(const nlohmann::json& j) { return rig_from_json(JsonView(j, "test-rig")); }

Rig lab_rig() { return rig_of(lab_json()); }

/// A CAFE standing still at x.
CafeMotion standing(const std::string& id, double x, double mass = 1.4) {
  return CafeMotion{id, mass, {{0.0, x}}, {}};
}

/// A CAFE at x0 that moves at speed v (signed) over [t_on, t_off].
CafeMotion moving(const std::string& id, double x0, double t_on, double t_off, double v, double mass = 1.4) {
  return CafeMotion{id, mass, {{0.0, x0}, {t_on, x0}, {t_off, x0 + v * (t_off - t_on)}}, {}};
}

double total_H(const Rig& rig) { return rig.cables.count * rig.cables.pretension_N; }

/// Taut-string sag (down +) at x for point loads on one span S, tension H.
double taut_sag(double S, double H, const std::vector<std::pair<double, double>>& loads_x_N, double x) {
  double z = 0;
  for (const auto& [xi, P] : loads_x_N) z += (x <= xi ? P * x * (S - xi) : P * xi * (S - x)) / (S * H);
  return z;
}

/// Times where a sampled signal crosses zero upwards (linear interpolation).
std::vector<double> up_crossings(const std::vector<double>& t, const std::vector<double>& f) {
  std::vector<double> out;
  for (std::size_t k = 1; k < f.size(); ++k) {
    if (f[k - 1] < 0 && f[k] >= 0) out.push_back(t[k - 1] + (t[k] - t[k - 1]) * (-f[k - 1]) / (f[k] - f[k - 1]));
  }
  return out;
}

}  // namespace

TEST_CASE("static equilibrium of the paper model matches the taut-string closed form", "[dynamics]") {
  const Rig rig = lab_rig();
  const double H = total_H(rig), S = rig.span_m, P = 1.4 * kGravity_mps2;
  SECTION("one CAFE at midspan: sag = P·S/(4H)") {
    const DynamicsModel m = make_dynamics_model(rig, {standing("A", 0.75)});
    const DynamicsState s = static_equilibrium(m, {0.75}, 0.0);
    CHECK(-s.z_m[0] == Approx(P * S / (4 * H)).epsilon(1e-3));
  }
  SECTION("the paper's lab case: two CAFEs at 0.643 m and 0.857 m sag about 2.5 mm") {
    const DynamicsModel m = make_dynamics_model(rig, {standing("A", 0.643), standing("B", 0.857)});
    const DynamicsState s = static_equilibrium(m, {0.643, 0.857}, 0.0);
    const std::vector<std::pair<double, double>> loads{{0.643, P}, {0.857, P}};
    CHECK(-s.z_m[0] == Approx(taut_sag(S, H, loads, 0.643)).epsilon(1e-3));
    CHECK(-s.z_m[1] == Approx(taut_sag(S, H, loads, 0.857)).epsilon(1e-3));
    CHECK(-s.z_m[0] == Approx(0.0025).epsilon(0.05));
  }
  SECTION("the paper's 10 m case: two CAFEs evenly spaced sag about 13 mm (P·S/(3H))") {
    nlohmann::json j = lab_json();
    j["span_m"] = 10.0;
    j["travel_m"] = {0.1, 9.9};
    const Rig r10 = rig_of(j);
    const DynamicsModel m = make_dynamics_model(r10, {standing("A", 10.0 / 3), standing("B", 20.0 / 3)});
    const DynamicsState s = static_equilibrium(m, {10.0 / 3, 20.0 / 3}, 0.0);
    CHECK(-s.z_m[0] == Approx(P * 10.0 / (3 * H)).epsilon(2e-3));
    CHECK(-s.z_m[0] == Approx(0.013).epsilon(0.01));
  }
  SECTION("an intermediate support splits the line into separate spans") {
    nlohmann::json j = lab_json();
    j["supports_m"] = {0.75};
    const Rig rs = rig_of(j);
    const DynamicsModel m = make_dynamics_model(rs, {standing("A", 0.4), standing("B", 1.2)});
    const DynamicsState s = static_equilibrium(m, {0.4, 1.2}, 0.0);
    CHECK(-s.z_m[0] == Approx(taut_sag(0.75, H, {{0.4, P}}, 0.4)).epsilon(1e-3));
    CHECK(-s.z_m[1] == Approx(taut_sag(0.75, H, {{0.45, P}}, 0.45)).epsilon(1e-3));
  }
}

TEST_CASE("cable self-weight: lumped nodes reproduce P·S/(4H) + w·S²/(8H)", "[dynamics]") {
  nlohmann::json j = lab_json();
  j["sag_model"] = "elastic";
  j["cables"]["EA_N"] = 27222.75;
  j["cables"]["mass_per_m_kg"] = 0.05;
  const Rig rig = rig_of(j);
  const double H = total_H(rig), S = rig.span_m, P = 1.4 * kGravity_mps2;
  const double w = rig.cables.count * 0.05 * kGravity_mps2;
  const double expected = P * S / (4 * H) + w * S * S / (8 * H);
  for (int nodes : {0, 4}) {
    DynamicsOptions o;
    o.cable_nodes = nodes;
    const DynamicsModel m = make_dynamics_model(rig, {standing("A", 0.75)}, o);
    const DynamicsState s = static_equilibrium(m, {0.75}, 0.0);
    INFO("nodes " << nodes);
    CHECK(-s.z_m[0] == Approx(expected).epsilon(2e-3));
    if (nodes > 0) {
      // node at a quarter of the left gap: x = 0.15 m
      const double xq = 0.75 / 5;
      const double zq = P * xq / (2 * H) + w * xq * (S - xq) / (2 * H);
      CHECK(-s.node_z_m[0] == Approx(zq).epsilon(2e-3));
    }
  }
}

TEST_CASE("small oscillation at midspan has omega = sqrt(2H/(m a)), c = 0 conserves energy", "[dynamics]") {
  const Rig rig = lab_rig();
  const double H = total_H(rig), a = rig.span_m / 2, m = 1.4;
  const double omega = std::sqrt(2 * H / (m * a));
  const double period = 2 * std::numbers::pi / omega;
  // default tolerances must meet the spec (< 0.1 % drift over 100 periods); tight ones
  // show the drift is integration error that shrinks with the tolerance
  for (const double abs_tol : {1e-9, 1e-11}) {
    DynamicsOptions o;
    o.damping_N_s_per_m = 0.0;
    o.abs_tol = abs_tol;
    o.rel_tol = abs_tol * 100;
    const DynamicsModel model = make_dynamics_model(rig, {standing("A", 0.75)}, o);
    const DynamicsState eq = static_equilibrium(model, {0.75}, 0.0);
    DynamicsState init = eq;
    init.z_m[0] += 1e-4;  // 0.1 mm off the equilibrium
    SimulationSettings s;
    s.t_end_s = 100 * period;
    s.dt_s = period / 200;
    s.initial = init;
    s.record_states = true;
    const SimulationResult r = simulate(model, s);
    std::vector<double> f(r.t_s.size());
    for (std::size_t k = 0; k < f.size(); ++k) f[k] = r.z_m[k] - eq.z_m[0];
    const auto up = up_crossings(r.t_s, f);
    REQUIRE(up.size() >= 98);
    const double measured = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
    INFO("abs_tol " << abs_tol);
    CHECK(measured == Approx(period).epsilon(5e-4));

    // energy drift relative to the oscillation energy (not the total, which hides it)
    const double E_eq = mechanical_energy_J(model, eq);
    const double E0 = mechanical_energy_J(model, r.states.front());
    double worst = 0;
    for (const DynamicsState& st : r.states) worst = std::max(worst, std::abs(mechanical_energy_J(model, st) - E0));
    const double oscillation_energy = E0 - E_eq;
    CHECK(oscillation_energy == Approx(0.5 * (2 * H / a) * 1e-8).epsilon(0.01));
    CHECK(worst / oscillation_energy < (abs_tol > 1e-10 ? 1e-3 : 1e-5));
  }
}

TEST_CASE("energy is conserved with lumped cable nodes and no damping", "[dynamics]") {
  nlohmann::json j = lab_json();
  j["cables"]["mass_per_m_kg"] = 0.02;
  const Rig rig = rig_of(j);
  DynamicsOptions o;
  o.damping_N_s_per_m = 0.0;
  o.cable_nodes = 3;
  o.cable_strain_damping_s = 0.0;
  const DynamicsModel model = make_dynamics_model(rig, {standing("A", 0.5), standing("B", 1.0)}, o);
  const DynamicsState eq = static_equilibrium(model, {0.5, 1.0}, 0.0);
  DynamicsState init = eq;
  init.z_m[0] -= 2e-4;
  init.node_z_m[5] += 1e-4;
  SimulationSettings s;
  s.t_end_s = 2.0;
  s.dt_s = 0.002;
  s.initial = init;
  s.record_states = true;
  const SimulationResult r = simulate(model, s);
  const double E_eq = mechanical_energy_J(model, eq);
  const double E0 = mechanical_energy_J(model, r.states.front());
  double worst = 0;
  for (const DynamicsState& st : r.states) worst = std::max(worst, std::abs(mechanical_energy_J(model, st) - E0));
  CHECK(worst / (E0 - E_eq) < 1e-4);
}

TEST_CASE("free decay matches the damping: log decrement = 2πζ/√(1−ζ²), ζ = c/(2mω)", "[dynamics]") {
  const Rig rig = lab_rig();
  const double H = total_H(rig), a = rig.span_m / 2, m = 1.4, c = rig.damping_N_s_per_m;
  const double omega = std::sqrt(2 * H / (m * a));
  const double zeta = c / (2 * m * omega);
  const double delta = 2 * std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta);
  const DynamicsModel model = make_dynamics_model(rig, {standing("A", 0.75)});
  const DynamicsState eq = static_equilibrium(model, {0.75}, 0.0);
  DynamicsState init = eq;
  init.z_m[0] += 1e-4;
  SimulationSettings s;
  const double period = 2 * std::numbers::pi / omega;
  s.t_end_s = 20 * period;
  s.dt_s = period / 400;
  s.initial = init;
  const SimulationResult r = simulate(model, s);
  // successive maxima of z − z_eq
  std::vector<double> peaks;
  for (std::size_t k = 1; k + 1 < r.z_m.size(); ++k) {
    const double f = r.z_m[k] - eq.z_m[0];
    if (f > 0 && f >= r.z_m[k - 1] - eq.z_m[0] && f > r.z_m[k + 1] - eq.z_m[0]) peaks.push_back(f);
  }
  REQUIRE(peaks.size() >= 15);
  const double measured = std::log(peaks.front() / peaks[15]) / 15;
  CHECK(measured == Approx(delta).epsilon(0.01));
}

TEST_CASE("settling after a clamp event follows the damping envelope", "[dynamics]") {
  // A CAFE at midspan picks up 0.5 kg as it clamps on (no motion excitation at midspan):
  // it rings about the new equilibrium with envelope exp(−c·t/(2m)); the 5 % band is
  // left for good at t = ln(20)·2m/c (within half a period).
  const Rig rig = lab_rig();
  CafeMotion c = moving("A", 0.75, 1.0, 4.0, 0.105);
  c.payloads.push_back({1.0, 100.0, 0.5});
  const DynamicsModel model = make_dynamics_model(rig, {c});
  SimulationSettings s;
  s.t_end_s = 4.0;
  s.settle_floor_m = 1e-9;
  const SimulationResult r = simulate(model, s);
  REQUIRE(r.events.size() == 2);
  const ClampEvent& on = r.events[0];
  CHECK(on.t_s == Approx(1.0));
  CHECK(on.clamp == ClampState::upper);
  const double m = 1.9, k = 2 * total_H(rig) / 0.75;
  CHECK(on.peak_deviation_m == Approx(0.5 * kGravity_mps2 / k).epsilon(0.02));
  const double expected = std::log(20.0) * 2 * m / rig.damping_N_s_per_m;
  const double half_period = std::numbers::pi / std::sqrt(k / m);
  CHECK(on.settling_time_s <= expected + 0.01);
  CHECK(on.settling_time_s >= expected - half_period - 0.01);
  CHECK(on.settled);
}

TEST_CASE("a moving CAFE follows the static sag curve", "[dynamics]") {
  const Rig rig = lab_rig();
  const DynamicsModel model = make_dynamics_model(rig, {moving("A", 0.2, 0.5, 10.5, 0.105)});
  SimulationSettings s;
  s.dt_s = 0.01;
  const SimulationResult r = simulate(model, s);
  const double H = total_H(rig), P = 1.4 * kGravity_mps2;
  // at t = 5.5 s the CAFE is at 0.725 m
  const std::size_t k = 550;
  REQUIRE(r.t_s[k] == Approx(5.5));
  CHECK(r.x_m[k] == Approx(0.725));
  CHECK(-r.z_m[k] == Approx(taut_sag(1.5, H, {{0.725, P}}, 0.725)).epsilon(0.01));
  // the clamp-on transient is micrometres (the sag curve's slope times v over omega)
  CHECK(r.cafes[0].peak_deviation_m < 1e-5);
  CHECK(r.cafes[0].peak_deviation_m > 1e-7);
  CHECK(r.cafes[0].peak_sag_m == Approx(P * 1.5 / (4 * H)).epsilon(0.01));
}

TEST_CASE("drive compliance: clamp-on rings at sqrt(k_d/m) and converges to the nominal path", "[dynamics]") {
  const Rig rig = lab_rig();
  DynamicsOptions o;
  o.drive_compliance = true;
  o.drive_damping_ratio = 0.05;
  const double x0 = 0.5, m = 1.4, v = 0.105;
  const DynamicsModel model = make_dynamics_model(rig, {moving("A", x0, 0.2, 2.2, v)}, o);
  SimulationSettings s;
  s.dt_s = 2e-4;
  s.t_end_s = 2.2;
  s.record_states = true;
  const SimulationResult r = simulate(model, s);
  const double EA = rig.axial_stiffness_N();
  // the clamp point moves, so k_d drifts slowly; use the value a few periods in
  std::vector<double> t, f;
  for (const DynamicsState& st : r.states) {
    if (st.t_s < 0.2 || st.t_s > 0.5) continue;
    t.push_back(st.t_s);
    f.push_back(st.xdot_mps[0] - v);
  }
  const auto up = up_crossings(t, f);
  REQUIRE(up.size() >= 5);
  const double measured = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
  const double a_mid = x0 + v * (0.5 * (up.front() + up.back()) - 0.2);
  const double kd = EA / (1.5 - a_mid);  // upper strand: pulled by the right roller
  const double wn = std::sqrt(kd / m);
  const double expected = 2 * std::numbers::pi / (wn * std::sqrt(1 - 0.05 * 0.05));
  CHECK(measured == Approx(expected).epsilon(0.01));
  // the velocity overshoots (the paper's clamp-on transient) and the position error decays
  CHECK(r.cafes[0].peak_speed_mps > 1.5 * v);
  const DynamicsState& last = r.states.back();
  CHECK(std::abs(last.x_m[0] - (x0 + v * 2.0)) < 1e-5);
}

TEST_CASE("clamping more CAFEs on at once gives larger vertical transients", "[dynamics]") {
  // Mechanism (see drive_forces in models/dynamics.cpp): the force accelerating each CAFE
  // at clamp-on is carried by the strand to its pulling roller; the strand is one of the
  // load-carrying cables, so its tension change ΔT moves every downstream CAFE's vertical
  // equilibrium (δz ≈ −z·ΔT/H). Simultaneous clamp-ons on one strand add their forces.
  // Without the drive refinement the only coupling is kinematic (moving along the sagged
  // cable), which partly cancels for a group: the paper's pair moving together rings less
  // than one alone, so the refinement is what reproduces the observation.
  const Rig rig = lab_rig();
  struct Peaks {
    double max = 0, sum = 0;
  };
  auto run = [&](const std::vector<double>& x0, int together, double stagger, bool compliance) {
    DynamicsOptions o;
    o.drive_compliance = compliance;
    std::vector<CafeMotion> cafes;
    for (std::size_t i = 0; i < x0.size(); ++i) {
      const double t_on = 0.5 + stagger * static_cast<double>(i);
      const std::string id(1, char('A' + i));
      cafes.push_back(static_cast<int>(i) < together ? moving(id, x0[i], t_on, t_on + 0.5, 0.105)
                                                     : standing(id, x0[i]));
    }
    SimulationSettings s;
    s.t_end_s = 0.5 + stagger * static_cast<double>(x0.size()) + 0.49;
    const SimulationResult r = simulate(make_dynamics_model(rig, cafes, o), s);
    Peaks p;
    for (const CafeDynamics& c : r.cafes) p.max = std::max(p.max, c.peak_deviation_m), p.sum += c.peak_deviation_m;
    return p;
  };
  SECTION("the paper's pair (0.643 m, 0.857 m): both at once ring more than one") {
    const std::vector<double> x0{0.643, 0.857};
    const Peaks one = run(x0, 1, 0, true), two = run(x0, 2, 0, true);
    INFO("one " << one.max << " two " << two.max);
    CHECK(two.max > 1.2 * one.max);
    CHECK(two.sum > 1.2 * one.sum);
    const Peaks rigid_one = run(x0, 1, 0, false), rigid_two = run(x0, 2, 0, false);
    CHECK(rigid_two.max < rigid_one.max);
  }
  SECTION("four CAFEs: 1, 2, 4 at once, and 4 staggered by 0.6 s") {
    const std::vector<double> x0{0.2, 0.35, 0.5, 0.65};
    const Peaks one = run(x0, 1, 0, true), two = run(x0, 2, 0, true), four = run(x0, 4, 0, true);
    const Peaks staggered = run(x0, 4, 0.6, true);
    INFO("sum of peaks 1: " << one.sum << " 2: " << two.sum << " 4: " << four.sum << " staggered: " << staggered.sum);
    CHECK(two.sum > 1.3 * one.sum);
    CHECK(four.sum > 1.2 * two.sum);
    CHECK(four.max > 1.5 * one.max);
    CHECK(staggered.sum < 0.75 * four.sum);
    CHECK(staggered.max < 0.75 * four.max);
  }
}

TEST_CASE("model validation rejects bad trajectories", "[dynamics]") {
  const Rig rig = lab_rig();
  CHECK_THROWS_AS(make_dynamics_model(rig, {standing("A", 1.6)}), std::invalid_argument);
  CHECK_THROWS_AS(make_dynamics_model(rig, {standing("A", 0.8), standing("B", 0.4)}), std::invalid_argument);
  CHECK_THROWS_AS(make_dynamics_model(rig, {CafeMotion{"A", 1.4, {{1.0, 0.5}, {0.5, 0.6}}, {}}}),
                  std::invalid_argument);
  DynamicsOptions o;
  o.cable_nodes = 2;  // the lab rig has no cable mass
  CHECK_THROWS_AS(make_dynamics_model(rig, {standing("A", 0.5)}, o), std::invalid_argument);
}

TEST_CASE("static limit equals solve_sag within 1 %", "[dynamics]") {
  auto check = [](const Rig& rig, const std::vector<double>& x, const std::vector<double>& mass) {
    std::vector<CafeMotion> cafes;
    std::vector<PointLoad> loads;
    for (std::size_t i = 0; i < x.size(); ++i) {
      cafes.push_back(standing("C" + std::to_string(i), x[i], mass[i]));
      loads.push_back({x[i], mass[i]});
    }
    const DynamicsModel m = make_dynamics_model(rig, cafes);
    // the dynamic model run long enough settles on the static solution too
    SimulationSettings s;
    s.t_end_s = 0.5;
    const SimulationResult r = simulate(m, s);
    const DynamicsState st = static_equilibrium(m, x, 0.0);
    const SagResult sag = solve_sag(rig, loads);
    for (std::size_t i = 0; i < x.size(); ++i) {
      INFO("rig " << rig.name << " CAFE at " << x[i]);
      CHECK(-st.z_m[i] == Approx(sag.sag_m[i]).epsilon(0.01));
      CHECK(-r.z_m[(r.t_s.size() - 1) * x.size() + i] == Approx(sag.sag_m[i]).epsilon(0.01));
    }
  };
  check(lab_rig(), {0.643, 0.857}, {1.4, 1.4});
  check(lab_rig(), {0.2, 0.75, 1.3}, {1.4, 2.0, 1.4});
  const Rig gh = load_rig_file(test::source_path("data/rigs/greenhouse-40m.json"));  // elastic, self-weight, supports
  check(gh, {1.8, 5.1, 8.0001 + 0.4, 21.6, 30.0, 38.0}, {1.4, 1.4, 1.9, 1.4, 1.4, 1.4});
}

TEST_CASE("a CAFE rides over an intermediate support", "[dynamics]") {
  nlohmann::json j = lab_json();
  j["supports_m"] = {0.75};
  const Rig rig = rig_of(j);
  // 0.6 → 0.9 m at 0.105 m/s, crossing the support at t ≈ 2.43 s
  const DynamicsModel model = make_dynamics_model(rig, {moving("A", 0.6, 1.0, 1.0 + 0.3 / 0.105, 0.105)});
  SimulationSettings s;
  s.tail_s = 2.0;
  const SimulationResult r = simulate(model, s);
  const double H = total_H(rig), P = 1.4 * kGravity_mps2;
  const double sag_end = taut_sag(0.75, H, {{0.15, P}}, 0.15);  // at rest 0.15 m into the right span
  CHECK(r.x_m.back() == Approx(0.9));
  CHECK(-r.z_m.back() == Approx(sag_end).epsilon(0.01));
  // over the support the CAFE is held up (within the 1 cm chord floor)
  double least = 1;
  for (double z : r.z_m) least = std::min(least, -z);
  CHECK(least < 0.1 * sag_end);
  CHECK(r.steps < 20000);
}

TEST_CASE("simulate counts its samples up front and stops at the step limit", "[dynamics][limits]") {
  CHECK(sample_count(1.0, 0.1) == 11);    // 0, 0.1, ..., 0.9, then 1.0
  CHECK(sample_count(1.05, 0.1) == 12);   // ..., 1.0, then 1.05
  CHECK(sample_count(1e-3, 0.1) == 2);    // 0 and the end
  const DynamicsModel model = make_dynamics_model(lab_rig(), {moving("A", 0.4, 0.5, 2.5, 0.105)});
  SimulationSettings s;
  s.t_end_s = 3.0;
  s.max_samples = 300;  // 301 samples at 0.01 s
  CHECK_THROWS_WITH(simulate(model, s), Catch::Contains("exceeds max_samples = 300"));
  s.max_samples = 301;
  const SimulationResult ok = simulate(model, s);
  CHECK(ok.t_s.size() == 301);
  s.max_steps = ok.steps - 1;
  CHECK_THROWS_AS(simulate(model, s), SimulationLimitExceeded);
}

TEST_CASE("a simulation stops with Interrupted when its terminate says so, and polls it as it goes", "[dynamics]") {
  const DynamicsModel model = make_dynamics_model(lab_rig(), {standing("A", 0.75)});
  SimulationSettings s;
  s.t_end_s = 20.0;
  s.dt_s = 0.01;
  s.initial = static_equilibrium(model, {0.75}, 0.0);
  s.initial->z_m[0] += 1e-4;  // a free decay: thousands of steps, polled every 256
  int polls = 0;
  s.terminate = [&] { return ++polls > 3; };  // the fourth poll stops it
  CHECK_THROWS_AS(simulate(model, s), Interrupted);
  CHECK(polls == 4);
  CHECK_FALSE(interrupted());  // the process-wide flag is left alone
  int more = 0;
  s.terminate = [&] { return ++more < 0; };  // polled, never true: the run ends as without it
  const SimulationResult r = simulate(model, s);
  CHECK(r.t_s.size() == 2001);
  CHECK(more == r.steps / 256);
}
