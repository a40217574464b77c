#include "tests/brute_force.hpp"

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <set>

namespace cafes::brute {

double uds_evaluate(const qcsp::Instance& inst, const std::vector<int>& assign, bool upward) {
  const int n = inst.n, q = inst.cranes, t = inst.travel, s = inst.safety;
  const auto& p = inst.p;
  const auto& l = inst.bay;
  std::set<std::pair<int, int>> prec(inst.phi.begin(), inst.phi.end());
  std::vector<std::vector<int>> seqs(q);
  for (int k = 0; k < q; ++k) {
    std::vector<int> tasks;
    for (int i = 0; i < n; ++i)
      if (assign[i] == k) tasks.push_back(i);
    std::stable_sort(tasks.begin(), tasks.end(), [&](int a, int b) { return upward ? l[a] < l[b] : -l[a] < -l[b]; });
    bool changed = true;
    while (changed) {
      changed = false;
      for (std::size_t a = 0; a + 1 < tasks.size(); ++a) {
        const int x = tasks[a], y = tasks[a + 1];
        if (l[x] == l[y] && prec.count({y, x})) {
          std::swap(tasks[a], tasks[a + 1]);
          changed = true;
        }
      }
    }
    seqs[k] = tasks;
  }
  std::vector<std::vector<std::pair<int, int>>> preds(n);
  for (const auto& seq : seqs)
    for (std::size_t a = 1; a < seq.size(); ++a) preds[seq[a]].push_back({seq[a - 1], t * std::abs(l[seq[a]] - l[seq[a - 1]])});
  for (auto [a, c] : prec) preds[c].push_back({a, 0});
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int v = assign[i], w = assign[j];
      if (v < w) {
        const int shortfall = (s + 1) * (w - v) - (l[j] - l[i]);
        if (shortfall > 0) {
          if (upward)
            preds[i].push_back({j, t * shortfall});
          else
            preds[j].push_back({i, t * shortfall});
        }
      }
    }
  std::vector<int> done(n, 0), state(n, 0);
  std::function<bool(int)> finish = [&](int v) {
    if (state[v] == 2) return true;
    if (state[v] == 1) return false;
    state[v] = 1;
    const int k = assign[v];
    int start = seqs[k][0] == v ? inst.ready[k] + t * std::abs(l[v] - inst.start[k]) : 0;
    for (auto [u, lag] : preds[v]) {
      if (!finish(u)) return false;
      start = std::max(start, done[u] + lag);
    }
    done[v] = start + p[v];
    state[v] = 2;
    return true;
  };
  for (int v = 0; v < n; ++v)
    if (!finish(v)) return -1;
  return *std::max_element(done.begin(), done.end());
}

double uds_best(const qcsp::Instance& inst) {
  double best = -1;
  std::vector<int> assign(inst.n, 0);
  for (;;) {
    for (bool up : {true, false}) {
      const double m = uds_evaluate(inst, assign, up);
      if (m >= 0 && (best < 0 || m < best)) best = m;
    }
    int i = 0;
    while (i < inst.n && ++assign[i] == inst.cranes) assign[i++] = 0;
    if (i == inst.n) break;
  }
  return best;
}

}  // namespace cafes::brute
