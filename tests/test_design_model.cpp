// The smooth line model handed to Ipopt: worst-case moments against brute force and
// the independent taut-string closed form, every derivative against finite differences.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "cafes/models/clamp_force.hpp"
#include "cafes/models/rig.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/planner/design/nlp/model.hpp"
#include "cafes/planner/design/nlp/solvers.hpp"

using namespace cafes::design;

namespace {

/// Brute force: slide a packed train of n loads over a span (and every subset size that
/// fits), evaluate the moment everywhere with models/sag.hpp's taut-string closed form.
double brute_worst_moment(double S, int count, double P, double p, double w) {
  cafes::Rig rig;
  rig.span_m = S;
  rig.cables.count = 1;
  rig.cables.pretension_N = 1.0;  // H = 1: sag = moment
  rig.cables.mass_per_m_kg = w / cafes::kGravity_mps2;
  rig.cables.EA_N = 1e9;
  double best = 0;
  for (int n = 1; n <= count; ++n) {
    if ((n - 1) * p > S) break;
    const int steps = 400;
    for (int k = 0; k <= steps; ++k) {
      const double first = 1e-9 + (S - (n - 1) * p - 2e-9) * k / steps;
      std::vector<cafes::PointLoad> loads;
      for (int i = 0; i < n; ++i) loads.push_back({first + i * p, P / cafes::kGravity_mps2});
      for (int j = 1; j < 400; ++j) best = std::max(best, cafes::taut_string_sag(rig, loads, S * j / 400.0));
      for (const auto& l : loads) best = std::max(best, cafes::taut_string_sag(rig, loads, l.position_m));
    }
  }
  return best;
}

LineProblemData sample_data(int cafes, double w, bool relaxed) {
  LineProblemData d;
  d.length_m = 50;
  d.cables = 6;
  d.cafes = cafes;
  d.load_N = 1.4 * cafes::kGravity_mps2;
  d.pitch_m = 0.14;
  d.w_N_per_m = w;
  d.cost_fixed = 4000;
  d.cost_support = 150;
  d.cost_anchor_per_N = 0.04;
  d.max_sag_m = 0.02;
  d.max_tension_N = 1750;
  d.max_anchor_N = 30000;
  d.clamp_holding_N = 23.8;
  d.cafe_mass_kg = 1.4;
  d.accel_mps2 = 2.1;
  d.kappa_sag = 0.9993;
  d.kappa_tension = 1.0004;
  d.relaxed = relaxed;
  d.span_min_m = 5;
  d.span_max_m = 50;
  d.fixed_moment_Nm = 160;
  d.fixed_shear_N = 45;
  d.fixed_supports = 3;
  return d;
}

}  // namespace

TEST_CASE("worst train moment: closed form for one and two loads", "[design][model]") {
  const double S = 10, P = 13.734, p = 0.14;
  // One load at midspan: P·S/4.
  CHECK(worst_train_moment(S, 1, P, p, 0).moment_Nm == Approx(P * S / 4).epsilon(1e-12));
  // Two loads: the critical load p/4 off midspan (moving-load rule), M = P(S − p/2)²/(2S).
  const TrainMoment two = worst_train_moment(S, 2, P, p, 0);
  CHECK(two.moment_Nm == Approx(P * (S - p / 2) * (S - p / 2) / (2 * S)).epsilon(1e-12));
  CHECK(std::abs(two.at_m - S / 2) == Approx(p / 4).epsilon(1e-9));
  // Self-weight alone adds w S²/8 at midspan for one load at midspan.
  CHECK(worst_train_moment(S, 1, P, p, 0.35).moment_Nm == Approx(P * S / 4 + 0.35 * S * S / 8).epsilon(1e-12));
}

TEST_CASE("worst train moment matches brute force over placements", "[design][model]") {
  for (const double S : {0.6, 3.0, 15.0}) {
    for (const int n : {1, 2, 3, 5, 8}) {
      for (const double w : {0.0, 0.35, 8.0}) {
        const double P = 13.734, p = 0.14;
        const double fast = worst_train_moment(S, n, P, p, w).moment_Nm;
        const double brute = brute_worst_moment(S, n, P, p, w);
        INFO("S = " << S << ", n = " << n << ", w = " << w);
        CHECK(fast >= brute * (1 - 1e-9));          // never below a placement that exists
        CHECK(fast <= brute * (1 + 2e-4) + 1e-12);  // and attained (up to the brute grid)
      }
    }
  }
}

TEST_CASE("span derivative of the worst moment and shear: finite differences", "[design][model]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> span(0.5, 40);
  for (int trial = 0; trial < 200; ++trial) {
    const double S = span(rng);
    const int n = 1 + trial % 6;
    const double w = (trial % 3) * 0.4;
    const TrainMoment t = worst_train_moment(S, n, 13.7, 0.14, w);
    const double h = 1e-6 * S;
    const double fd = (worst_train_moment(S + h, n, 13.7, 0.14, w).moment_Nm -
                       worst_train_moment(S - h, n, 13.7, 0.14, w).moment_Nm) / (2 * h);
    INFO("S = " << S << ", n = " << n << ", w = " << w);
    CHECK(t.dmoment_dspan == Approx(fd).epsilon(1e-5).margin(1e-7));
    double dV = 0;
    worst_end_shear(S, n, 13.7, 0.14, w, &dV);
    const double fdV = (worst_end_shear(S + h, n, 13.7, 0.14, w) - worst_end_shear(S - h, n, 13.7, 0.14, w)) / (2 * h);
    CHECK(dV == Approx(fdV).epsilon(1e-5).margin(1e-9));
  }
}

TEST_CASE("every gradient and Jacobian handed to Ipopt matches finite differences", "[design][model]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> T_kN(0.2, 2.0), span(5.5, 49.5);
  for (const bool relaxed : {true, false}) {
    for (int cafes = 1; cafes <= 5; ++cafes) {
      for (const double w : {0.0, 0.353}) {
        const LineProblem prob(sample_data(cafes, w, relaxed));
        const int n = prob.n(), m = prob.m();
        for (int trial = 0; trial < 10; ++trial) {
          std::vector<double> x = {T_kN(rng), span(rng)};
          x.resize(n);
          std::vector<double> grad(n), jac(m * n), g0(m), g1(m), g2(m);
          prob.grad_f(x.data(), grad.data());
          prob.jac_g(x.data(), jac.data());
          for (int j = 0; j < n; ++j) {
            const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
            std::vector<double> xp = x, xm = x;
            xp[j] += h;
            xm[j] -= h;
            const double fd = (prob.f(xp.data()) - prob.f(xm.data())) / (2 * h);
            INFO("relaxed " << relaxed << ", cafes " << cafes << ", w " << w << ", x = (" << x[0] << ", "
                            << (n > 1 ? x[1] : 0) << "), variable " << j);
            CHECK(grad[j] == Approx(fd).epsilon(1e-6).margin(1e-8));
            prob.g(xp.data(), g1.data());
            prob.g(xm.data(), g2.data());
            for (int i = 0; i < m; ++i) {
              const double fdg = (g1[i] - g2[i]) / (2 * h);
              INFO("constraint " << constraint_name(i));
              CHECK(jac[i * n + j] == Approx(fdg).epsilon(1e-6).margin(1e-10 * std::max(1.0, std::abs(g1[i]))));
            }
          }
        }
      }
    }
  }
}

TEST_CASE("NLopt finds the analytic worst placement from an even start", "[design][model]") {
  // 12 m line, one support at 5 m, three CAFEs, elastic model with self-weight.
  cafes::Rig rig;
  rig.span_m = 12;
  rig.supports_m = {5};
  rig.cables.count = 6;
  rig.cables.pretension_N = 700;
  rig.cables.EA_N = 27222;
  rig.cables.mass_per_m_kg = 0.006;
  rig.sag_model = cafes::SagModel::elastic;
  const double pitch = 0.14, lo = 0.06, hi = 11.94;
  auto sag = [&](const std::vector<double>& x) {
    std::vector<cafes::PointLoad> loads;
    for (double xi : x) loads.push_back({xi, 1.4});
    return cafes::solve_sag_elastic(rig, loads).max_sag_m;
  };
  // Analytic worst: the packed train in the 7 m span at the closed-form position.
  const double w = 6 * 0.006 * cafes::kGravity_mps2;
  const TrainMoment tm = worst_train_moment(7, 3, 1.4 * cafes::kGravity_mps2, pitch, w);
  const std::vector<double> analytic = {5 + tm.first_m, 5 + tm.first_m + pitch, 5 + tm.first_m + 2 * pitch};
  const double s_analytic = sag(analytic);
  CHECK(s_analytic == Approx(tm.moment_Nm / (6 * 700)).epsilon(2e-3));  // elastic ≈ taut string
  const PlacementSearch ps = search_worst_placement(sag, lo, hi, pitch, {{3, 6, 9}}, 2000);
  INFO("NLopt " << ps.sag_m << " at " << ps.positions_m[0] << ", analytic " << s_analytic << " at " << analytic[0]);
  CHECK(ps.sag_m == Approx(s_analytic).epsilon(1e-4));
  CHECK(ps.positions_m[0] == Approx(analytic[0]).margin(0.05));
  for (std::size_t i = 1; i < ps.positions_m.size(); ++i) CHECK(ps.positions_m[i] - ps.positions_m[i - 1] >= pitch - 1e-9);
}
