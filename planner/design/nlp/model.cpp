#include "cafes/planner/design/nlp/model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cafes/core/error.hpp"
#include "cafes/models/clamp_force.hpp"

namespace cafes::design {

namespace {

/// Moment at x of a unit load at a on a simply supported span S (the influence line).
double influence(double x, double a, double S) { return x <= a ? x * (S - a) / S : a * (S - x) / S; }

int loads_that_fit(double span_m, int count, double pitch_m) {
  if (pitch_m <= 0) return count;
  const double fit = std::floor(span_m / pitch_m + 1e-9) + 1;  // a double: no overflow for tiny pitches
  return fit >= count ? count : std::max(1, static_cast<int>(fit));
}

}  // namespace

TrainMoment worst_train_moment(double S, int count, double P, double p, double w) {
  CAFES_REQUIRE(S > 0 && count >= 1 && P >= 0 && p >= 0 && w >= 0,
                "span " << S << ", count " << count << ", load " << P << ", pitch " << p << ", w " << w);
  const int n = loads_that_fit(S, count, p);
  std::vector<double> o(n);
  for (int i = 0; i < n; ++i) o[i] = (i - (n - 1) / 2.0) * p;
  const double c_lo = (n - 1) * p / 2.0, c_hi = S - c_lo;

  auto moment = [&](double x, double c) {
    double M = w * x * (S - x) / 2;
    for (int i = 0; i < n; ++i) M += P * influence(x, c + o[i], S);
    return M;
  };
  // ∂M/∂S with x and c held (d/dS of x(S−a)/S and a(S−x)/S is x·a/S²).
  auto dM_dS = [&](double x, double c) {
    double d = w * x / 2;
    for (int i = 0; i < n; ++i) d += P * x * (c + o[i]) / (S * S);
    return d;
  };
  // ∂M/∂c with x held.
  auto dM_dc = [&](double x, double c) {
    double d = 0;
    for (int i = 0; i < n; ++i) d += P * (x <= c + o[i] ? -x / S : (S - x) / S);
    return d;
  };

  TrainMoment best;
  best.moment_Nm = -std::numeric_limits<double>::infinity();
  best.loads = n;
  auto consider = [&](double M, double dM, double c, double x) {
    if (M > best.moment_Nm + 1e-12 * std::abs(M)) {
      best.moment_Nm = M;
      best.dmoment_dspan = dM;
      best.first_m = c + o[0];
      best.at_m = x;
    }
  };
  const bool can_move = c_hi > c_lo;
  // (a) the moment under load k; f(c) = M(c + o_k; c) is a concave quadratic in c with
  // f'(c) = P·n·(S − 2c − o_k)/S + w·(S − 2x)/2.
  for (int k = 0; k < n; ++k) {
    const double denom = 2 * P * n / S + w;
    double c = denom > 0 ? (P * n / S * (S - o[k]) + w * (S / 2 - o[k])) / denom : S / 2;
    bool at_hi = false;
    if (c >= c_hi) {
      c = c_hi;
      at_hi = can_move;
    } else if (c < c_lo) {
      c = c_lo;
    }
    const double x = c + o[k];
    double d = dM_dS(x, c);
    if (at_hi) d += P * n * (S - 2 * c - o[k]) / S + w * (S - 2 * x) / 2;  // dc/dS = 1 on the upper bound
    consider(moment(x, c), d, c, x);
  }
  // (b) between loads M is jointly a saddle in (x, c) (∂²M/∂x∂c = −P·n/S, ∂²M/∂c² = 0), so
  // an interior maximum off the loads needs c on a bound; then x is a parabola vertex.
  if (w > 0) {
    for (const double c : {c_lo, c_hi}) {
      double RL = w * S / 2;
      for (int i = 0; i < n; ++i) RL += P * (S - (c + o[i])) / S;
      for (int j = 0; j <= n; ++j) {
        const double lo = j == 0 ? 0.0 : c + o[j - 1];
        const double hi = j == n ? S : c + o[j];
        const double xv = (RL - P * j) / w;
        if (xv > lo && xv < hi) {
          double d = dM_dS(xv, c);
          if (c == c_hi && can_move) d += dM_dc(xv, c);
          consider(moment(xv, c), d, c, xv);
        }
      }
    }
  }
  return best;
}

double span_max_moment(double S, const std::vector<double>& at_m, double P, double w) {
  CAFES_REQUIRE(S > 0, "span " << S);
  std::vector<double> a = at_m;
  std::sort(a.begin(), a.end());
  double RL = w * S / 2;
  for (double x : a) RL += P * (S - x) / S;
  auto M = [&](double x) {
    double m = RL * x - w * x * x / 2;
    for (double ai : a) {
      if (ai < x) m -= P * (x - ai);
    }
    return m;
  };
  double best = 0;
  for (double x : a) best = std::max(best, M(x));
  if (w > 0) {
    for (std::size_t j = 0; j <= a.size(); ++j) {
      const double lo = j == 0 ? 0.0 : a[j - 1], hi = j == a.size() ? S : a[j];
      const double xv = (RL - P * static_cast<double>(j)) / w;
      if (xv > lo && xv < hi) best = std::max(best, M(xv));
    }
  }
  return best;
}

double worst_end_shear(double S, int count, double P, double p, double w, double* dV) {
  const int n = loads_that_fit(S, count, p);
  // Loads at i·p from the end (the first just beside the support).
  const double V = P * (n - p * n * (n - 1) / (2 * S)) + w * S / 2;
  if (dV) *dV = P * p * n * (n - 1) / (2 * S * S) + w / 2;
  return V;
}

const char* constraint_name(int which) {
  switch (which) {
    case kSag: return "worst_sag";
    case kTension: return "max_tension_per_cable";
    case kAnchor: return "anchor_load_total";
    case kClamp: return "clamp_holding";
    default: return "?";
  }
}

const char* constraint_unit(int which) { return which == kSag ? "m" : "N"; }

LineProblem::LineProblem(LineProblemData data) : d_(std::move(data)) {
  CAFES_REQUIRE(d_.length_m > 0 && d_.cables >= 1 && d_.cafes >= 1, "line " << d_.length_m << " m");
  if (d_.relaxed) CAFES_REQUIRE(d_.span_min_m > 0 && d_.span_min_m <= d_.span_max_m, d_.span_min_m << ".." << d_.span_max_m);
}

void LineProblem::bounds(double* lo, double* hi) const {
  lo[0] = 1e-3;                            // 1 N
  hi[0] = 10 * d_.max_tension_N / 1000.0;  // far above what the tension limit allows
  if (d_.relaxed) {
    lo[1] = d_.span_min_m;
    hi[1] = d_.span_max_m;
  }
}

void LineProblem::upper(double* u) const {
  u[kSag] = d_.max_sag_m;
  u[kTension] = d_.max_tension_N;
  u[kAnchor] = d_.max_anchor_N;
  u[kClamp] = d_.clamp_holding_N;
}

void LineProblem::span_terms(const double* x, double& M, double& dM, double& V, double& dV) const {
  if (d_.relaxed) {
    const TrainMoment tm = worst_train_moment(x[1], d_.cafes, d_.load_N, d_.pitch_m, d_.w_N_per_m);
    M = tm.moment_Nm;
    dM = tm.dmoment_dspan;
    V = worst_end_shear(x[1], d_.cafes, d_.load_N, d_.pitch_m, d_.w_N_per_m, &dV);
  } else {
    M = d_.fixed_moment_Nm;
    V = d_.fixed_shear_N;
    dM = dV = 0;
  }
}

std::vector<double> LineProblem::start() const {
  std::vector<double> x(n());
  double lo[2], hi[2];
  bounds(lo, hi);
  if (d_.relaxed) x[1] = 0.5 * (d_.span_min_m + d_.span_max_m);
  double M, dM, V, dV;
  span_terms(x.data(), M, dM, V, dV);
  const double T = d_.kappa_sag * M / (d_.cables * d_.max_sag_m);  // sag limit met with equality
  x[0] = std::clamp(T / 1000.0, lo[0], hi[0]);
  return x;
}

double LineProblem::f(const double* x) const {
  double M, dM, V, dV;
  span_terms(x, M, dM, V, dV);
  const double H = d_.cables * 1000.0 * x[0];
  const double Q = std::hypot(H, V);
  const double supports = d_.relaxed ? d_.length_m / x[1] - 1 : d_.fixed_supports;
  return d_.cost_fixed + d_.cost_support * supports + d_.cost_anchor_per_N * d_.kappa_tension * Q;
}

void LineProblem::grad_f(const double* x, double* gr) const {
  double M, dM, V, dV;
  span_terms(x, M, dM, V, dV);
  const double H = d_.cables * 1000.0 * x[0];
  const double Q = std::hypot(H, V);
  const double ca = d_.cost_anchor_per_N * d_.kappa_tension;
  gr[0] = ca * H / Q * d_.cables * 1000.0;
  if (d_.relaxed) gr[1] = -d_.cost_support * d_.length_m / (x[1] * x[1]) + ca * V / Q * dV;
}

void LineProblem::g(const double* x, double* out) const {
  double M, dM, V, dV;
  span_terms(x, M, dM, V, dV);
  const double H = d_.cables * 1000.0 * x[0];
  const double Q = std::hypot(H, V);
  out[kSag] = d_.kappa_sag * M / H;
  out[kTension] = d_.kappa_tension * Q / d_.cables;
  out[kAnchor] = d_.kappa_tension * Q;
  out[kClamp] = d_.cafe_mass_kg * (kGravity_mps2 * V / Q + d_.accel_mps2);
}

void LineProblem::jac_g(const double* x, double* J) const {
  double M, dM, V, dV;
  span_terms(x, M, dM, V, dV);
  const int nn = n();
  const double dH = d_.cables * 1000.0;  // dH/dx0
  const double H = dH * x[0];
  const double Q = std::hypot(H, V);
  const double Q3 = Q * Q * Q;
  const double mg = d_.cafe_mass_kg * kGravity_mps2;
  J[kSag * nn + 0] = -d_.kappa_sag * M / (H * H) * dH;
  J[kTension * nn + 0] = d_.kappa_tension * H / Q * dH / d_.cables;
  J[kAnchor * nn + 0] = d_.kappa_tension * H / Q * dH;
  J[kClamp * nn + 0] = -mg * V * H / Q3 * dH;
  if (d_.relaxed) {
    J[kSag * nn + 1] = d_.kappa_sag * dM / H;
    J[kTension * nn + 1] = d_.kappa_tension * V / Q * dV / d_.cables;
    J[kAnchor * nn + 1] = d_.kappa_tension * V / Q * dV;
    J[kClamp * nn + 1] = mg * H * H / Q3 * dV;
  }
}

}  // namespace cafes::design
