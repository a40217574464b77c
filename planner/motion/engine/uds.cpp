#include "cafes/planner/motion/engine/uds.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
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
  spos_.resize(n);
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
  // Interference arcs. Of the tasks of one other CAFE that a task conflicts with, only the
  // last in that CAFE's sweep sequence needs an arc: the earlier ones end no later than it
  // minus the travel between them, which covers their larger lag (the arcs they would add
  // are implied). Found by binary search in the position-sorted sequences.
  for (int c = 0; c < n; ++c) {
    spos_[c].clear();
    for (int j : seq_[c]) spos_[c].push_back(pos_[j]);
  }
  if (upward) {
    // i (on a) waits for the last task j on b > a with pos_j < pos_i + dist (ascending sequences)
    for (int a = 0; a < n; ++a)
      for (int i : seq_[a])
        for (int b = a + 1; b < n; ++b) {
          const auto& sp = spos_[b];
          const double thr = pos_[i] + dist_[a][b] - kEps;
          const int k = static_cast<int>(std::lower_bound(sp.begin(), sp.end(), thr) - sp.begin()) - 1;
          if (k < 0) continue;
          const int j = seq_[b][k];
          add_arc(j, i, (dist_[a][b] - (pos_[j] - pos_[i])) / v);
        }
  } else {
    // j (on b) waits for the last task i on a < b with pos_i > pos_j − dist (descending sequences)
    for (int b = 1; b < n; ++b)
      for (int j : seq_[b])
        for (int a = 0; a < b; ++a) {
          const auto& sp = spos_[a];
          const double thr = pos_[j] - dist_[a][b] + kEps;
          // number of leading entries with position > thr (sp is descending)
          const int cnt = static_cast<int>(std::lower_bound(sp.begin(), sp.end(), thr, std::greater<double>()) - sp.begin());
          if (cnt == 0) continue;
          const int i = seq_[a][cnt - 1];
          add_arc(i, j, (dist_[a][b] - (pos_[j] - pos_[i])) / v);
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
