#include "cafes/planner/motion/engine/two_pass.hpp"

#include <algorithm>
#include <cmath>

namespace cafes::engine {

namespace {
constexpr double kEps = 1e-9;
}  // namespace

TwoPass::TwoPass(const Problem& problem) : SweepLine(problem) {
  const int m = p_.n_jobs;
  indeg_.resize(m);
  arc_off_.resize(m + 1);
  arc_n_.resize(m);
}

double TwoPass::evaluate(const std::vector<int>& cafe, const std::vector<char>& pass, bool first_up,
                         std::vector<double>* start, double* sum_end) {
  const int n = p_.n_cafes, m = p_.n_jobs;
  const double v = p_.speed_mps;
  for (auto& s : seq_) s.clear();
  for (char k : {0, 1})
    for (int j : (k == 0) == first_up ? up_order_ : down_order_)
      if (pass[j] == k) seq_[cafe[j]].push_back(j);
  initial_starts(cafe);
  arcs_.clear();
  for (int j = 0; j < m; ++j)
    for (int q : p_.jobs[j].preds) arcs_.push_back({q, j, 0.0});
  for (const auto& s : seq_)
    for (int k = 1; k < static_cast<int>(s.size()); ++k)
      arcs_.push_back({s[k - 1], s[k], std::abs(pos_[s[k]] - pos_[s[k - 1]]) / v});
  // interference: i on a, j on b > a closer than d; which goes first (see the header)
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const double d = dist_[a][b];
      if (d <= kEps) continue;
      for (int i : seq_[a])
        for (int j : seq_[b]) {
          const double gap = pos_[j] - pos_[i];
          if (gap >= d - kEps) continue;
          const double lag = (d - gap) / v;
          // the earlier pass first; within a pass, upward the higher CAFE is ahead, downward the lower
          const bool j_first = pass[i] != pass[j] ? pass[j] < pass[i] : (pass[i] == 0) == first_up;
          if (j_first)
            arcs_.push_back({j, i, lag});
          else
            arcs_.push_back({i, j, lag});
        }
    }
  // longest paths in topological order (Kahn); jobs left over lie on or after a cycle
  std::fill(arc_n_.begin(), arc_n_.end(), 0);
  std::fill(indeg_.begin(), indeg_.end(), 0);
  for (const Arc& e : arcs_) {
    ++arc_n_[e.from];
    ++indeg_[e.to];
  }
  arc_off_[0] = 0;
  for (int j = 0; j < m; ++j) arc_off_[j + 1] = arc_off_[j] + arc_n_[j];
  arc_to_.resize(arcs_.size());
  arc_lag_.resize(arcs_.size());
  std::fill(arc_n_.begin(), arc_n_.end(), 0);
  for (const Arc& e : arcs_) {
    const int k = arc_off_[e.from] + arc_n_[e.from]++;
    arc_to_[k] = e.to;
    arc_lag_[k] = e.lag;
  }
  queue_.clear();
  for (int j = 0; j < m; ++j)
    if (indeg_[j] == 0) queue_.push_back(j);
  double mk = 0;
  for (std::size_t h = 0; h < queue_.size(); ++h) {
    const int u = queue_[h];
    end_[u] = est_[u] + dur_[u];
    mk = std::max(mk, end_[u]);
    for (int k = arc_off_[u]; k < arc_off_[u + 1]; ++k) {
      const int w = arc_to_[k];
      est_[w] = std::max(est_[w], end_[u] + arc_lag_[k]);
      if (--indeg_[w] == 0) queue_.push_back(w);
    }
  }
  unscheduled_ = m - static_cast<int>(queue_.size());
  return finish(mk, start, sum_end);
}

}  // namespace cafes::engine
