// Layouts and placements of the design pipeline (see layout.hpp).
#include "cafes/planner/design/pipeline/layout.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "cafes/models/clamp_force.hpp"
#include "cafes/planner/design/nlp/model.hpp"

namespace cafes::design {

Layout make_layout(double L, std::vector<double> supports) {
  Layout l;
  l.supports_m = std::move(supports);
  l.bounds_m.push_back(0);
  for (double s : l.supports_m) l.bounds_m.push_back(s);
  l.bounds_m.push_back(L);
  for (std::size_t i = 0; i + 1 < l.bounds_m.size(); ++i) {
    l.max_span_m = std::max(l.max_span_m, l.bounds_m[i + 1] - l.bounds_m[i]);
  }
  return l;
}

std::optional<std::vector<double>> greedy_supports(double L, const std::vector<double>& posts, double max_span) {
  std::vector<double> out;
  double at = 0;
  std::size_t i = 0;
  const double tol = 1e-9 * L;
  while (L - at > max_span + tol) {
    std::optional<double> next;
    while (i < posts.size() && posts[i] - at <= max_span + tol) {
      if (posts[i] > at) next = posts[i];
      ++i;
    }
    if (!next) return std::nullopt;
    out.push_back(*next);
    at = *next;
  }
  return out;
}

std::vector<Layout> candidate_layouts(double L, const std::vector<double>& posts) {
  std::vector<double> pts = {0};
  for (double p : posts) pts.push_back(p);
  pts.push_back(L);
  std::vector<double> spans;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (std::size_t j = i + 1; j < pts.size(); ++j) spans.push_back(pts[j] - pts[i]);
  }
  std::sort(spans.begin(), spans.end(), std::greater<>());
  spans.erase(std::unique(spans.begin(), spans.end()), spans.end());
  // Every span d >= the longest span m of the last layout found gives a layout with as
  // many supports (one with m exists, and the greedy is optimal), so the scan jumps
  // straight to the first span below m: one greedy run per layout, not per span.
  std::vector<Layout> out;
  for (auto it = spans.begin(); it != spans.end();) {
    const double d = *it;
    const auto s = greedy_supports(L, posts, d);
    if (!s) break;  // smaller spans are not achievable either
    if (!out.empty() && out.back().supports_m.size() == s->size()) {
      if (d < out.back().max_span_m) out.back() = make_layout(L, *s);
    } else {
      out.push_back(make_layout(L, *s));
    }
    it = std::upper_bound(it + 1, spans.end(), out.back().max_span_m, std::greater<>());
  }
  return out;
}

House make_house(const Greenhouse& g) {
  House h;
  h.g = &g;
  h.L = g.length_m;
  h.lo = g.cafe.length_m / 2;
  h.hi = g.length_m - g.cafe.length_m / 2;
  h.pitch = g.cafe.length_m + g.limits.min_gap_m;
  h.mass_kg = g.cafe.mass_kg + g.cafe.payload_kg;
  h.load_N = h.mass_kg * kGravity_mps2;
  h.w_N_per_m = g.cable.count * g.cable.mass_per_m_kg * kGravity_mps2;
  h.holding_N = g.friction * hertz_force_N(g.pad_modulus_Pa, g.cam_radius_m, g.pad_deformation_m);
  h.accel_mps2 = g.speed_mps / g.accel_time_s;
  for (double p : g.posts_x_m) {
    if (p > 1e-9 * h.L && p < h.L * (1 - 1e-9)) h.posts.push_back(p);
  }
  h.layouts = candidate_layouts(h.L, h.posts);
  h.n_fit = std::floor((h.hi - h.lo) / h.pitch + 1e-9) + 1;
  return h;
}

std::vector<double> normalise(const House& h, const Layout& layout, std::vector<double> x) {
  std::sort(x.begin(), x.end());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = std::max(x[i], i == 0 ? h.lo : x[i - 1] + h.pitch);
  }
  for (std::size_t i = x.size(); i-- > 0;) {
    x[i] = std::min(x[i], i + 1 == x.size() ? h.hi : x[i + 1] - h.pitch);
  }
  for (double& xi : x) {
    xi = std::clamp(xi, h.lo, h.hi);
    for (double s : layout.supports_m) {
      if (std::abs(xi - s) < 1e-7) xi = s + 1e-6;
    }
  }
  return x;
}

std::vector<PointLoad> loads_at(const House& h, const std::vector<double>& x) {
  std::vector<PointLoad> loads;
  for (double xi : x) loads.push_back({xi, h.mass_kg});
  return loads;
}

double layout_moment(const House& h, const Layout& layout, const std::vector<double>& x) {
  double best = 0;
  for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
    const double a = layout.bounds_m[s], b = layout.bounds_m[s + 1];
    std::vector<double> in;
    for (double xi : x) {
      if (xi > a && xi < b) in.push_back(xi - a);
    }
    best = std::max(best, span_max_moment(b - a, in, h.load_N, h.w_N_per_m));
  }
  return best;
}

double moment_at(const House& h, const Layout& layout, const std::vector<double>& x, double x_m) {
  for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
    const double a = layout.bounds_m[s], b = layout.bounds_m[s + 1];
    if (x_m < a || x_m > b) continue;
    const double S = b - a, u = x_m - a;
    double M = h.w_N_per_m * u * (S - u) / 2;
    for (double xi : x) {
      if (xi > a && xi < b) {
        const double ai = xi - a;
        M += h.load_N * (u <= ai ? u * (S - ai) / S : ai * (S - u) / S);
      }
    }
    return M;
  }
  return 0;
}

double layout_shear(const House& h, const Layout& layout, const std::vector<double>& x) {
  double best = 0;
  for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
    const double a = layout.bounds_m[s], b = layout.bounds_m[s + 1], S = b - a;
    double RL = h.w_N_per_m * S / 2, RR = RL;
    for (double xi : x) {
      if (xi > a && xi < b) {
        RL += h.load_N * (b - xi) / S;
        RR += h.load_N * (xi - a) / S;
      }
    }
    best = std::max({best, RL, RR});
  }
  return best;
}

std::vector<double> even_placement(const House& h, int n) {
  std::vector<double> x;
  for (int i = 1; i <= n; ++i) x.push_back(h.L * i / (n + 1));
  return x;
}

std::vector<double> analytic_placement(const House& h, const Layout& layout, int n) {
  double best = -1;
  std::vector<double> x;
  for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
    const double a = layout.bounds_m[s], b = layout.bounds_m[s + 1];
    const TrainMoment tm = worst_train_moment(b - a, n, h.load_N, h.pitch, h.w_N_per_m);
    if (tm.moment_Nm > best + 1e-12) {
      best = tm.moment_Nm;
      x.clear();
      for (int i = 0; i < tm.loads; ++i) x.push_back(a + tm.first_m + i * h.pitch);
      const bool left_half = a + (b - a) / 2 < h.L / 2;
      for (int i = 0; i < n - tm.loads; ++i) x.push_back(left_half ? h.hi - i * h.pitch : h.lo + i * h.pitch);
    }
  }
  return normalise(h, layout, x);
}

std::vector<double> tension_placement(const House& h, const Layout& layout, int n) {
  std::size_t longest = 0;
  for (std::size_t s = 0; s + 1 < layout.bounds_m.size(); ++s) {
    if (layout.bounds_m[s + 1] - layout.bounds_m[s] > layout.bounds_m[longest + 1] - layout.bounds_m[longest]) {
      longest = s;
    }
  }
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(layout.bounds_m[longest] + 1e-6 + i * h.pitch);
  return normalise(h, layout, x);
}

}  // namespace cafes::design
