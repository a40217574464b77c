#include "cafes/planner/motion/engine/uds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace cafes::engine {

namespace {
constexpr double kEps = 1e-9;
// depth-first states of a job
constexpr char kNew = 0, kOpen = 1, kDone = 2, kCut = 3;  // kCut: after a cycle, no start time
}  // namespace

SweepLine::SweepLine(const Problem& problem) : p_(problem) {
  const int n = p_.n_cafes, m = p_.n_jobs;
  dist_.assign(n, std::vector<double>(n, 0.0));
  for (int v = 0; v < n; ++v)
    for (int w = v + 1; w < n; ++w) dist_[v][w] = dist_[v][w - 1] + p_.gap_m[w - 1];
  pos_.resize(m);
  dur_.resize(m);
  std::vector<int> rank(m);
  for (int j = 0; j < m; ++j) {
    pos_[j] = p_.jobs[j].slot_m[0];
    dur_[j] = p_.jobs[j].duration_s;
  }
  for (int i = 0; i < m; ++i) rank[p_.topo[i]] = i;
  up_order_.resize(m);
  std::iota(up_order_.begin(), up_order_.end(), 0);
  down_order_ = up_order_;
  std::sort(up_order_.begin(), up_order_.end(), [&](int a, int b) {
    return pos_[a] != pos_[b] ? pos_[a] < pos_[b] : rank[a] < rank[b];
  });
  std::sort(down_order_.begin(), down_order_.end(), [&](int a, int b) {
    return pos_[a] != pos_[b] ? pos_[a] > pos_[b] : rank[a] < rank[b];
  });
  seq_.resize(n);
  est_.resize(m);
  end_.resize(m);
}

void SweepLine::initial_starts(const std::vector<int>& cafe) {
  const int n = p_.n_cafes, m = p_.n_jobs;
  for (int j = 0; j < m; ++j) est_[j] = std::max(p_.jobs[j].release_s, p_.ready_s[cafe[j]]);
  for (int c = 0; c < n; ++c) {
    const auto& s = seq_[c];
    if (s.empty()) continue;
    const double d0 = std::abs(pos_[s[0]] - p_.x0_m[c]);
    est_[s[0]] = std::max(est_[s[0]], p_.ready_s[c] + (d0 > kEps ? p_.engage_delay_s + d0 / p_.speed_mps : 0.0));
  }
}

double SweepLine::finish(double mk, std::vector<double>* start, double* sum_end) {
  if (unscheduled_ > 0) return std::numeric_limits<double>::infinity();
  // due times count as infeasible for these evaluators
  for (int j = 0; j < p_.n_jobs; ++j)
    if (end_[j] > p_.jobs[j].due_s + kEps) {
      unscheduled_ = 1;
      return std::numeric_limits<double>::infinity();
    }
  if (start) *start = est_;
  if (sum_end) {
    double s = 0;
    for (const auto& q : seq_)
      if (!q.empty()) s += end_[q.back()];
    *sum_end = s;
  }
  return mk;
}

Uds::Uds(const Problem& problem) : SweepLine(problem) {
  const int n = p_.n_cafes, m = p_.n_jobs;
  // in-arcs of job j: its sequence predecessor, one per other CAFE, its `after` tasks
  in_off_.resize(m + 1);
  for (int j = 0; j < m; ++j) in_off_[j + 1] = in_off_[j] + n + static_cast<int>(p_.jobs[j].preds.size());
  in_n_.resize(m);
  same_pos_.resize(m);
  for (int j = 0; j < m; ++j)
    for (int q : p_.jobs[j].preds)
      if (pos_[q] == pos_[j]) {
        same_pos_[j].push_back(q);
        same_pos_[q].push_back(~j);
      }
  state_.resize(m);
  cursor_.resize(m);
  next_.resize(n);
  ptr_.resize(static_cast<std::size_t>(n) * n);
  spos_.resize(n);
}

double Uds::evaluate(const std::vector<int>& cafe, bool upward, std::vector<double>* start, double* sum_end) {
  const int n = p_.n_cafes;
  for (int c = 0; c < n; ++c) {
    seq_[c].clear();
    spos_[c].clear();
  }
  for (int j : upward ? up_order_ : down_order_) {
    seq_[cafe[j]].push_back(j);
    spos_[cafe[j]].push_back(pos_[j]);
  }
  initial_starts(cafe);
  unscheduled_ = 0;
  double mk = 0;
  if (!sweep(upward, &mk)) mk = search_arcs(upward);
  return finish(mk, start, sum_end);
}

bool Uds::crosses_after(const std::vector<int>& cafe, bool upward, int j) const {
  for (int e : same_pos_[j]) {
    // (first, then) of the pair: first must not be behind in the sweep
    const int q = e >= 0 ? e : ~e;
    const int a = e >= 0 ? cafe[q] : cafe[j], b = e >= 0 ? cafe[j] : cafe[q];
    if ((upward ? a < b : a > b) && dist_[std::min(a, b)][std::max(a, b)] > kEps) return true;
  }
  return false;
}

template <class F>
bool Uds::in_arcs(int c, int k, bool upward, F&& f) {
  const int n = p_.n_cafes;
  const double v = p_.speed_mps;
  const int i = seq_[c][k];
  if (k > 0) {
    const int q = seq_[c][k - 1];
    if (!f(q, std::abs(pos_[i] - pos_[q]) / v)) return false;
  }
  // Interference arcs. Of the tasks of one other CAFE that a task conflicts with, only the
  // last in that CAFE's sweep sequence needs an arc: the earlier ones end no later than it
  // minus the travel between them, which covers their larger lag (the arcs they would add
  // are implied). Along a sequence that last task moves on monotonically (ptr_).
  if (upward) {
    // i (on c) waits for the last task j on b > c with pos_j < pos_i + d (ascending sequences)
    for (int b = c + 1; b < n; ++b) {
      const auto& sp = spos_[b];
      int& last = ptr_[c * n + b];
      const double d = dist_[c][b], thr = pos_[i] + d - kEps;
      while (last + 1 < static_cast<int>(sp.size()) && sp[last + 1] < thr) ++last;
      if (last >= 0 && !f(seq_[b][last], (d - (sp[last] - pos_[i])) / v)) return false;
    }
  } else {
    // i (on c) waits for the last task j on a < c with pos_j > pos_i − d (descending sequences)
    for (int a = 0; a < c; ++a) {
      const auto& sp = spos_[a];
      int& cnt = ptr_[a * n + c];
      const double d = dist_[a][c], thr = pos_[i] - d + kEps;
      while (cnt < static_cast<int>(sp.size()) && sp[cnt] > thr) ++cnt;
      if (cnt > 0 && !f(seq_[a][cnt - 1], (d - (pos_[i] - sp[cnt - 1])) / v)) return false;
    }
  }
  for (int q : p_.jobs[i].preds)
    if (!f(q, 0.0)) return false;
  return true;
}

void Uds::reset_merges(bool upward) {
  // ptr_[a·n + b], a < b: upward the index in b's sequence of the last task a's current one waits
  // for (−1: none), downward how many of a's tasks b's current one waits for (the last of them)
  std::fill(ptr_.begin(), ptr_.end(), upward ? -1 : 0);
}

bool Uds::sweep(bool upward, double* mk) {
  const int n = p_.n_cafes, m = p_.n_jobs;
  std::fill(state_.begin(), state_.end(), kNew);
  std::fill(next_.begin(), next_.end(), 0);
  reset_merges(upward);
  const double sign = upward ? 1.0 : -1.0;
  *mk = 0;
  for (int step = 0; step < m; ++step) {
    int c = -1;
    double least = std::numeric_limits<double>::infinity();
    for (int k = 0; k < n; ++k)
      if (next_[k] < static_cast<int>(seq_[k].size())) {
        const double key = sign * (spos_[k][next_[k]] - dist_[0][k]);
        if (key < least) least = key, c = k;
      }
    const int i = seq_[c][next_[c]];
    double e = est_[i];
    const bool decided = in_arcs(c, next_[c], upward, [&](int j, double lag) {
      if (state_[j] != kDone) return false;  // a source later in the key order
      e = std::max(e, end_[j] + lag);
      return true;
    });
    if (!decided) return false;
    state_[i] = kDone;
    est_[i] = e;
    end_[i] = e + dur_[i];
    *mk = std::max(*mk, end_[i]);
    ++next_[c];
  }
  return true;
}

double Uds::search_arcs(bool upward) {
  const int n = p_.n_cafes, m = p_.n_jobs;
  in_src_.resize(in_off_[m]);  // the arcs' room: only once they are needed
  in_lag_.resize(in_off_[m]);
  std::fill(in_n_.begin(), in_n_.end(), 0);
  reset_merges(upward);
  for (int c = 0; c < n; ++c)
    for (int k = 0; k < static_cast<int>(seq_[c].size()); ++k)
      in_arcs(c, k, upward, [&, i = seq_[c][k]](int j, double lag) {
        add_arc(j, i, lag);
        return true;
      });
  // longest paths: depth-first along the in-arcs; a job on a cycle or after one has no start
  std::fill(state_.begin(), state_.end(), kNew);
  unscheduled_ = 0;
  double mk = 0;
  for (int root = 0; root < m; ++root) {
    if (state_[root] != kNew) continue;
    stack_.assign(1, root);
    while (!stack_.empty()) {
      const int u = stack_.back();
      if (state_[u] == kNew) {
        state_[u] = kOpen;
        cursor_[u] = 0;
      }
      bool cut = false, deeper = false;
      for (; cursor_[u] < in_n_[u]; ++cursor_[u]) {
        const int s = in_src_[in_off_[u] + cursor_[u]];
        if (state_[s] == kNew) {
          stack_.push_back(s);
          deeper = true;
          break;
        }
      }
      if (deeper) continue;
      stack_.pop_back();
      double e = est_[u];
      for (int k = in_off_[u]; k < in_off_[u] + in_n_[u]; ++k) {
        const int s = in_src_[k];
        if (state_[s] != kDone) cut = true;  // open: a cycle through u; cut: after one
        e = std::max(e, end_[s] + in_lag_[k]);
      }
      if (cut) {
        state_[u] = kCut;
        ++unscheduled_;
        continue;
      }
      state_[u] = kDone;
      est_[u] = e;
      end_[u] = e + dur_[u];
      mk = std::max(mk, end_[u]);
    }
  }
  return mk;
}

}  // namespace cafes::engine
