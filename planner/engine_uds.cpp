#include "planner/engine_uds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cafes::engine {

namespace {
constexpr double kEps = 1e-9;
}

Uds::Uds(const Problem& problem) : p_(problem) {
  const int n = p_.n_cafes, m = p_.n_jobs;
  dist_.assign(n, std::vector<double>(n, 0.0));
  for (int v = 0; v < n; ++v)
    for (int w = v + 1; w < n; ++w) dist_[v][w] = dist_[v][w - 1] + p_.gap_m[w - 1];
  pos_.resize(m);
  dur_.resize(m);
  rank_.resize(m);
  for (int j = 0; j < m; ++j) {
    pos_[j] = p_.jobs[j].slot_m[0];
    dur_[j] = p_.jobs[j].duration_s;
  }
  for (int i = 0; i < m; ++i) rank_[p_.topo[i]] = i;
  seq_.resize(n);
  head_.resize(m);
  indeg_.resize(m);
  est_.resize(m);
  end_.resize(m);
}

void Uds::add_arc(int from, int to, double lag) {
  next_.push_back(head_[from]);
  to_.push_back(to);
  lag_.push_back(lag);
  head_[from] = static_cast<int>(to_.size()) - 1;
  ++indeg_[to];
}

double Uds::evaluate(const std::vector<int>& cafe, bool upward, std::vector<double>* start, double* sum_end) {
  const int n = p_.n_cafes, m = p_.n_jobs;
  const double v = p_.speed_mps;
  for (auto& s : seq_) s.clear();
  for (int j = 0; j < m; ++j) seq_[cafe[j]].push_back(j);
  std::fill(head_.begin(), head_.end(), -1);
  std::fill(indeg_.begin(), indeg_.end(), 0);
  next_.clear();
  to_.clear();
  lag_.clear();
  for (int j = 0; j < m; ++j) est_[j] = p_.jobs[j].release_s;
  for (int c = 0; c < n; ++c) {
    auto& s = seq_[c];
    if (s.empty()) continue;
    std::sort(s.begin(), s.end(), [&](int a, int b) {
      if (pos_[a] != pos_[b]) return upward ? pos_[a] < pos_[b] : pos_[a] > pos_[b];
      return rank_[a] < rank_[b];
    });
    const double d0 = std::abs(pos_[s[0]] - p_.x0_m[c]);
    est_[s[0]] = std::max({est_[s[0]], p_.ready_s[c] + (d0 > kEps ? p_.engage_delay_s + d0 / v : 0.0)});
    for (std::size_t k = 1; k < s.size(); ++k) add_arc(s[k - 1], s[k], std::abs(pos_[s[k]] - pos_[s[k - 1]]) / v);
    for (int j : s) est_[j] = std::max(est_[j], p_.ready_s[c]);
  }
  for (int j = 0; j < m; ++j)
    for (int q : p_.jobs[j].preds) add_arc(q, j, 0.0);
  for (int i = 0; i < m; ++i) {
    const int a = cafe[i];
    for (int j = 0; j < m; ++j) {
      const int b = cafe[j];
      if (a >= b) continue;
      const double shortfall = dist_[a][b] - (pos_[j] - pos_[i]);
      if (shortfall > kEps) {
        if (upward)
          add_arc(j, i, shortfall / v);  // the CAFE behind (a) waits for b to move on
        else
          add_arc(i, j, shortfall / v);
      }
    }
  }
  // longest path by Kahn's algorithm
  queue_.clear();
  for (int j = 0; j < m; ++j)
    if (indeg_[j] == 0) queue_.push_back(j);
  std::size_t qh = 0;
  double mk = 0;
  while (qh < queue_.size()) {
    const int u = queue_[qh++];
    end_[u] = est_[u] + dur_[u];
    mk = std::max(mk, end_[u]);
    for (int e = head_[u]; e >= 0; e = next_[e]) {
      const int w = to_[e];
      est_[w] = std::max(est_[w], end_[u] + lag_[e]);
      if (--indeg_[w] == 0) queue_.push_back(w);
    }
  }
  unscheduled_ = m - static_cast<int>(queue_.size());
  if (unscheduled_ > 0) return std::numeric_limits<double>::infinity();
  if (start) *start = est_;
  if (sum_end) {
    double s = 0;
    for (int c = 0; c < n; ++c)
      if (!seq_[c].empty()) s += end_[seq_[c].back()];
    *sum_end = s;
  }
  // due times count as infeasible for this evaluator
  for (int j = 0; j < m; ++j)
    if (end_[j] > p_.jobs[j].due_s + kEps) {
      unscheduled_ = 1;
      return std::numeric_limits<double>::infinity();
    }
  return mk;
}

}  // namespace cafes::engine
