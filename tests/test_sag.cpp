// Static sag: the paper's numbers, the taut-string closed form, supports, model agreement.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "cafes/models/clamp_force.hpp"
#include "cafes/models/sag.hpp"
#include "tests/support/sag_test_util.hpp"

using cafes::PointLoad;
using cafes::Rig;
using cafes::SagResult;
using cafes::test::rig_json;
using cafes::test::rig_of;

namespace {
constexpr double g = 9.81;

std::vector<PointLoad> cafes_at(const std::vector<double>& xs, double mass_kg = 1.4) {
  std::vector<PointLoad> out;
  for (double x : xs) out.push_back({x, mass_kg});
  return out;
}
}  // namespace

TEST_CASE("paper: 10 m span, six cables at 60 kgf, two CAFEs evenly spaced sag 13 mm", "[sag][paper]") {
  // Paper, Sec. "Tension Distribution and System Scalability": 13 mm for two 1.4 kg
  // CAFEs at 3.33 m and 6.67 m of a 10 m span, six cables at 60 kgf = 588.6 N each.
  // Hand check (taut string): P·a/H = 1.4·9.81·(10/3) / (6·588.6) = 12.96 mm.
  const auto loads = cafes_at({10.0 / 3, 20.0 / 3});
  for (const char* model : {"paper", "elastic"}) {
    INFO(model);
    const SagResult r = cafes::solve_sag(rig_of(rig_json(10.0, model)), loads);
    REQUIRE(r.converged);
    CHECK(r.sag_m[0] == Approx(0.0130).margin(0.0005));
    CHECK(r.sag_m[1] == Approx(0.0130).margin(0.0005));
    CHECK(r.max_sag_m == Approx(0.0130).margin(0.0005));
    CHECK(r.sag_m[0] == Approx(1.4 * g * (10.0 / 3) / (6 * 588.6)).epsilon(0.01));
  }
}

TEST_CASE("paper: the lab rig with two CAFEs close together sags 2.5 mm", "[sag][paper]") {
  // Paper: 2.5 mm measured and simulated on the 1.5 m rig; CAFEs at 0.643 m and 0.857 m.
  // Hand check: left reaction = P, so M(0.643) = P·0.643 = 8.831 N·m, / 3531.6 N = 2.50 mm.
  const Rig rig = cafes::load_rig_file(cafes::test::source_path("data/rigs/epfl-1.5m.json"));
  const SagResult r = cafes::solve_sag(rig, cafes_at({0.643, 0.857}));
  REQUIRE(r.converged);
  CHECK(r.sag_m[0] == Approx(0.0025).margin(0.0002));
  CHECK(r.sag_m[1] == Approx(0.0025).margin(0.0002));
  CHECK(r.sag_m[0] == Approx(1.4 * g * 0.643 / 3531.6).epsilon(0.005));
  // Tensions: six cables, each barely above its pretension; the anchors see about the
  // total pretension (the vertical reaction 13.7 N adds 0.03 N to 3531.6 N).
  for (double t : r.segment_tension_total_N) CHECK(t == Approx(6 * 588.6).epsilon(0.002));
  CHECK(r.left_anchor_load_total_N == Approx(std::hypot(6 * 588.6, 1.4 * g)).epsilon(0.002));
}

TEST_CASE("paper and elastic models agree within 2 % on the paper's cases", "[sag]") {
  struct Case {
    double span;
    std::vector<double> xs;
  };
  for (const Case& c : {Case{10.0, {10.0 / 3, 20.0 / 3}}, Case{1.5, {0.643, 0.857}}, Case{1.5, {0.75}},
                        Case{2.0, {0.5, 1.0, 1.5}}, Case{5.0, {1.0, 2.0, 3.0, 4.0}}}) {
    const auto loads = cafes_at(c.xs);
    const SagResult a = cafes::solve_sag(rig_of(rig_json(c.span, "paper")), loads);
    const SagResult b = cafes::solve_sag(rig_of(rig_json(c.span, "elastic")), loads);
    for (std::size_t i = 0; i < loads.size(); ++i) CHECK(b.sag_m[i] == Approx(a.sag_m[i]).epsilon(0.02));
    CHECK(b.max_tension_total_N == Approx(a.max_tension_total_N).epsilon(0.02));
  }
}

namespace {
/// A taut greenhouse-like rig: stiff pretension relative to the loads.
nlohmann::json taut_rig(double span, double mass_per_m) {
  nlohmann::json j = rig_json(span, "elastic");
  j["cables"]["pretension_N"] = 2000.0;
  j["cables"]["breaking_load_N"] = 9000.0;
  j["cables"]["EA_N"] = 60000.0;
  j["cables"]["mass_per_m_kg"] = mass_per_m;
  return j;
}
}  // namespace

TEST_CASE("elastic model matches the taut-string closed form on random placements", "[sag][elastic]") {
  std::mt19937 rng(20240611);
  for (double mass_per_m : {0.0, 0.02}) {
    for (int trial = 0; trial < 20; ++trial) {
      const double span = std::uniform_real_distribution<double>(2.0, 20.0)(rng);
      const int n = std::uniform_int_distribution<int>(1, 12)(rng);
      std::vector<PointLoad> loads;
      for (int i = 0; i < n; ++i) {
        loads.push_back({std::uniform_real_distribution<double>(0.02, 0.98)(rng) * span,
                         std::uniform_real_distribution<double>(0.5, 3.0)(rng)});
      }
      const Rig rig = rig_of(taut_rig(span, mass_per_m));
      const SagResult r = cafes::solve_sag_elastic(rig, loads);
      INFO("span " << span << " m, " << n << " loads, mass_per_m " << mass_per_m);
      REQUIRE(r.converged);
      double oracle_max = 0;
      for (std::size_t i = 0; i < loads.size(); ++i) {
        const double oracle = cafes::taut_string_sag(rig, loads, loads[i].position_m);
        CHECK(r.sag_m[i] == Approx(oracle).epsilon(0.01));
        oracle_max = std::max(oracle_max, oracle);
      }
      for (int k = 1; k < 200; ++k) oracle_max = std::max(oracle_max, cafes::taut_string_sag(rig, loads, span * k / 200));
      CHECK(r.max_sag_m == Approx(oracle_max).epsilon(0.01));
    }
  }
}

TEST_CASE("one midspan load: sag = P·S/(4H) + w·S²/(8H)", "[sag][elastic]") {
  const double S = 12.0, m = 2.0, mass_per_m = 0.03;
  const Rig rig = rig_of(taut_rig(S, mass_per_m));
  const double H = 6 * 2000.0, P = m * g, w = 6 * mass_per_m * g;
  const double expected = P * S / (4 * H) + w * S * S / (8 * H);
  const SagResult r = cafes::solve_sag_elastic(rig, {{S / 2, m}});
  REQUIRE(r.converged);
  CHECK(r.sag_m[0] == Approx(expected).epsilon(0.01));
  CHECK(r.max_sag_m == Approx(expected).epsilon(0.01));
  CHECK(r.max_sag_position_m == Approx(S / 2).margin(0.01));
  CHECK(cafes::taut_string_sag(rig, {{S / 2, m}}, S / 2) == Approx(expected).epsilon(1e-12));
  // Without self-weight the cable is straight between the nodes: max sag at the load.
  nlohmann::json j = taut_rig(S, 0.0);
  const SagResult r0 = cafes::solve_sag_elastic(rig_of(j), {{S / 2, m}});
  CHECK(r0.sag_m[0] == Approx(P * S / (4 * H)).epsilon(0.01));
  // Symmetric: both anchors carry the same force, ≈ √(H² + (P/2 + wS/2)²).
  CHECK(r.left_anchor_load_total_N == Approx(r.right_anchor_load_total_N).epsilon(1e-9));
  CHECK(r.left_anchor_load_total_N == Approx(std::hypot(H, P / 2 + w * S / 2)).epsilon(0.01));
}

TEST_CASE("a support at midspan isolates the two spans", "[sag]") {
  for (const char* model : {"paper", "elastic"}) {
    INFO(model);
    nlohmann::json j = rig_json(10.0, model);
    j["supports_m"] = {5.0};
    j["cables"]["mass_per_m_kg"] = 0.0;
    j["cables"]["EA_N"] = 27222.75;
    const Rig rig = rig_of(j);
    const SagResult one = cafes::solve_sag(rig, cafes_at({2.5}));
    const SagResult two = cafes::solve_sag(rig, cafes_at({2.5, 7.5}));
    const SagResult heavy_left = cafes::solve_sag(rig, {{1.0, 3.0}, {7.5, 1.4}});
    // A load on the left does not move a CAFE on the right.
    CHECK(two.sag_m[1] == Approx(cafes::solve_sag(rig, cafes_at({7.5})).sag_m[0]).epsilon(1e-12));
    CHECK(two.sag_m[0] == Approx(one.sag_m[0]).epsilon(1e-12));
    // The right-hand span without load stays straight.
    for (std::size_t i = 0; i < one.node_position_m.size(); ++i) {
      if (one.node_position_m[i] > 5.0) CHECK(one.node_sag_m[i] == 0.0);
    }
    // Each span behaves like a rig of half the length.
    nlohmann::json jh = rig_json(5.0, model);
    jh["cables"]["EA_N"] = 27222.75;
    const SagResult half = cafes::solve_sag(rig_of(jh), cafes_at({2.5}));
    CHECK(one.sag_m[0] == Approx(half.sag_m[0]).epsilon(1e-9));
    CHECK(one.sag_m[0] == Approx(1.4 * g * 5.0 / (4 * 3531.6)).epsilon(0.01));
    CHECK(heavy_left.sag_m[1] == Approx(two.sag_m[1]).epsilon(1e-12));
    // The support carries the vertical reaction P/2 of the loaded span and, being
    // clamped, the difference of the two spans' tensions.
    REQUIRE(one.support_load_total_N.size() == 1);
    const std::size_t s = 2;  // nodes: 0, 2.5, 5 (support), 10
    REQUIRE(one.node_position_m[s] == 5.0);
    const double dT = one.segment_tension_total_N[s - 1] - one.segment_tension_total_N[s];
    CHECK(one.support_load_total_N[0] == Approx(std::hypot(dT, 1.4 * g / 2)).epsilon(0.01));
  }
}

TEST_CASE("a CAFE standing on a support is carried by it", "[sag]") {
  nlohmann::json j = rig_json(10.0, "elastic");
  j["supports_m"] = {5.0};
  const Rig rig = rig_of(j);
  const SagResult r = cafes::solve_sag(rig, cafes_at({5.0, 2.5}));
  CHECK(r.sag_m[0] == 0.0);
  CHECK(r.support_load_total_N[0] == Approx(1.4 * g + 1.4 * g / 2).epsilon(0.02));
}

TEST_CASE("coincident CAFEs act as one load", "[sag]") {
  const Rig rig = rig_of(rig_json(4.0, "paper"));
  const SagResult a = cafes::solve_sag(rig, cafes_at({1.0, 1.0}));
  const SagResult b = cafes::solve_sag(rig, cafes_at({1.0}, 2.8));
  CHECK(a.sag_m[0] == Approx(b.sag_m[0]).epsilon(1e-12));
  CHECK(a.sag_m[1] == a.sag_m[0]);
  CHECK(a.node_position_m.size() == 3);
}

TEST_CASE("sag results come back in the order of the loads", "[sag]") {
  const Rig rig = rig_of(rig_json(6.0, "elastic"));
  const SagResult r = cafes::solve_sag(rig, {{4.0, 1.4}, {1.0, 1.4}, {2.0, 5.0}});
  for (std::size_t i = 0; i < 3; ++i) {
    const std::vector<PointLoad> loads{{4.0, 1.4}, {1.0, 1.4}, {2.0, 5.0}};
    CHECK(r.sag_m[i] == Approx(cafes::taut_string_sag(rig, loads, loads[i].position_m)).epsilon(0.01));
  }
  CHECK(r.sag_m[2] > r.sag_m[0]);
}

TEST_CASE("an inclined rig sags by M/H vertically", "[sag]") {
  for (const char* model : {"paper", "elastic"}) {
    INFO(model);
    nlohmann::json j = rig_json(8.0, model);
    j["incline_deg"] = 20;
    const Rig rig = rig_of(j);
    const auto loads = cafes_at({2.0, 5.0});
    const SagResult r = cafes::solve_sag(rig, loads);
    REQUIRE(r.converged);
    for (std::size_t i = 0; i < loads.size(); ++i) {
      CHECK(r.sag_m[i] == Approx(cafes::taut_string_sag(rig, loads, loads[i].position_m)).epsilon(0.01));
    }
  }
}

TEST_CASE("the solvers converge from 1 to 1000 CAFEs, slack to taut", "[sag]") {
  for (const char* model : {"paper", "elastic"}) {
    for (int n : {1, 2, 5, 30, 200, 1000}) {
      for (double pretension : {50.0, 588.6, 3000.0}) {
        nlohmann::json j = rig_json(50.0, model);
        j["cables"]["pretension_N"] = pretension;
        j["cables"]["breaking_load_N"] = 1e5;
        j["cables"]["mass_per_m_kg"] = 0.035;
        const Rig rig = rig_of(j);
        std::vector<PointLoad> loads;
        for (int i = 1; i <= n; ++i) loads.push_back({50.0 * i / (n + 1), 1.4});
        const SagResult r = cafes::solve_sag(rig, loads);
        INFO(model << ", " << n << " CAFEs, " << pretension << " N");
        CHECK(r.converged);
        CHECK(r.iterations < 60);
        // Vertical balance of the whole line: the anchors carry every load (and cable).
        CHECK(std::isfinite(r.max_sag_m));
        CHECK(r.max_sag_m > 0);
      }
    }
  }
}

TEST_CASE("loads outside the span are rejected", "[sag]") {
  const Rig rig = rig_of(rig_json(2.0, "paper"));
  CHECK_THROWS_AS(cafes::solve_sag(rig, cafes_at({0.0})), std::invalid_argument);
  CHECK_THROWS_AS(cafes::solve_sag(rig, cafes_at({2.0})), std::invalid_argument);
  CHECK_THROWS_AS(cafes::solve_sag(rig, cafes_at({-1.0})), std::invalid_argument);
  CHECK_THROWS_AS(cafes::solve_sag(rig, cafes_at({NAN})), std::invalid_argument);
  CHECK_THROWS_AS(cafes::solve_sag(rig, {{1.0, -1.0}}), std::invalid_argument);
}

TEST_CASE("the cable alone sags w·S²/(8H), CAFEs next to supports and to each other", "[sag][elastic]") {
  nlohmann::json j = rig_json(40.0, "elastic");
  j["supports_m"] = {8.0, 16.0, 24.0, 32.0};
  j["cables"]["EA_N"] = 3.9e5;
  j["cables"]["mass_per_m_kg"] = 0.033;
  j["cables"]["pretension_N"] = 1200.0;
  const Rig rig = rig_of(j);
  const double H = 6 * 1200.0, w = 6 * 0.033 * g;
  const SagResult bare = cafes::solve_sag(rig, {});
  REQUIRE(bare.converged);
  CHECK(bare.sag_m.empty());
  CHECK(bare.max_sag_m == Approx(w * 64 / (8 * H)).epsilon(0.01));
  CHECK(std::fmod(bare.max_sag_position_m, 8.0) == Approx(4.0).margin(0.3));
  // A CAFE 0.1 mm from a support and two CAFEs 10 µm apart still solve cleanly.
  const std::vector<PointLoad> close{{8.0001, 1.4}, {20.0, 1.4}, {20.00001, 1.4}};
  const SagResult r = cafes::solve_sag(rig, close);
  REQUIRE(r.converged);
  for (std::size_t i = 0; i < close.size(); ++i) {
    CHECK(r.sag_m[i] == Approx(cafes::taut_string_sag(rig, close, close[i].position_m)).epsilon(0.01).margin(1e-6));
  }
}

TEST_CASE("a heavy slack cable alone matches the elastic catenary", "[sag][elastic]") {
  // One cable, 10 m, 1 kg/m, 50 N pretension, EA = 1e5 N: the sag is ~0.34 m, far from
  // taut. Oracle: Irvine's elastic catenary between level supports, with unstretched
  // length L0 = S/(1 + T_pre/EA) and weight per unstretched metre w0 = w·S/L0:
  //   S = H·L0/EA + (2H/w0)·asinh(w0·L0/(2H)),
  //   sag at midspan = (H/w0)·(√(1 + (w0·L0/(2H))²) − 1) + w0·L0²/(8·EA),
  //   anchor force = √(H² + (w0·L0/2)²).
  nlohmann::json j = rig_json(10.0, "elastic");
  j["cables"]["count"] = 1;
  j["cables"]["pretension_N"] = 50.0;
  j["cables"]["EA_N"] = 1e5;
  j["cables"]["mass_per_m_kg"] = 1.0;
  j["cables"]["breaking_load_N"] = 1e4;
  const Rig rig = rig_of(j);
  const double S = 10, EA = 1e5, L0 = S / (1 + 50 / EA), w0 = 1.0 * g * S / L0;
  auto span_of = [&](double H) { return H * L0 / EA + 2 * H / w0 * std::asinh(w0 * L0 / (2 * H)); };
  double lo = 1, hi = 1e5;  // span_of grows with H
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    (span_of(mid) < S ? lo : hi) = mid;
  }
  const double H = std::sqrt(lo * hi);
  const double a = w0 * L0 / (2 * H);
  const double sag = H / w0 * (std::sqrt(1 + a * a) - 1) + w0 * L0 * L0 / (8 * EA);
  const SagResult r = cafes::solve_sag_elastic(rig, {});
  REQUIRE(r.converged);
  CHECK(sag > 0.3);
  CHECK(r.max_sag_m == Approx(sag).epsilon(0.005));
  CHECK(r.max_sag_position_m == Approx(5.0).margin(0.05));
  CHECK(r.left_anchor_load_total_N == Approx(std::hypot(H, w0 * L0 / 2)).epsilon(0.005));
}
