#include "cafes/planner/motion/engine/exact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cafes::engine {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool on_grid(double x, double unit) {
  const double q = x / unit;
  return std::abs(q - std::round(q)) <= 1e-9 * std::max(1.0, std::abs(q));
}

class Exact {
 public:
  Exact(const Problem& p, const Bounds& base, double incumbent, const std::function<bool(long long)>& stop)
      : p_(p), base_(base), stop_(stop), n_(p.n_cafes), m_(p.n_jobs) {
    v_ = p.speed_mps;
    unit_ = optimum_grid_s(p);
    ub_ = incumbent;
    D_.assign(n_, std::vector<double>(n_, 0.0));
    for (int i = 0; i < n_; ++i)
      for (int k = i + 1; k < n_; ++k) D_[i][k] = D_[k][i] = D_[i][k - 1] + p.gap_m[k - 1];
    x_.resize(m_);
    dur_.resize(m_);
    for (int j = 0; j < m_; ++j) x_[j] = p.jobs[j].slot_m[0], dur_[j] = p.jobs[j].duration_s;
    // earliest start of job j on CAFE k against the start positions (every CAFE making room)
    est0_.assign(m_, std::vector<double>(n_, kInf));
    for (int j = 0; j < m_; ++j)
      for (int k : p.jobs[j].blocks) {
        double t = std::max(p.jobs[j].release_s, p.ready_s[k]);
        for (int i = 0; i < n_; ++i) {
          // CAFE i ≤ k must stand at most x_j − D_ik, CAFE i ≥ k at least x_j + D_ki (k itself: at x_j)
          double need = 0;
          if (i <= k) need = std::max(need, p.x0_m[i] + D_[i][k] - x_[j]);
          if (i >= k) need = std::max(need, x_[j] + D_[k][i] - p.x0_m[i]);
          if (need > 1e-12) t = std::max(t, p.ready_s[i] + p.engage_delay_s + need / v_);
        }
        est0_[j][k] = t;
      }
    T_.assign(n_, 0.0);
    P_.assign(n_, 0.0);
    used_.assign(n_, 0);
    placed_.assign(m_, 0);
    start_.assign(m_, 0.0);
    end_.assign(m_, 0.0);
    cafe_.assign(m_, -1);
    order_.assign(m_, -1);
    could_.assign(m_ + 1, std::vector<double>(static_cast<std::size_t>(m_) * n_, kInf));
    first_.assign(m_, kInf);
    by_pos_.resize(m_);
    for (int j = 0; j < m_; ++j) by_pos_[j] = j;
    std::sort(by_pos_.begin(), by_pos_.end(), [&](int a, int b) { return x_[a] != x_[b] ? x_[a] < x_[b] : a < b; });
    for (double g : p.gap_m) gmin_ = std::min(gmin_, g);
    for (int j = 0; j < m_; ++j) remaining_ += dur_[j];
  }

  ExactResult run(double root_lb) {
    ExactResult r;
    r.lower_bound_s = root_lb;
    if (unit_ > 0) r.lower_bound_s = std::ceil(root_lb / unit_ - 1e-9) * unit_;
    if (std::isfinite(ub_) && !(r.lower_bound_s < ub_ - 1e-9 * std::max(1.0, ub_))) {
      r.complete = true;  // the bound already reaches the incumbent
      r.lower_bound_s = std::min(r.lower_bound_s, ub_);
      return r;
    }
    dfs(0, 0.0, 0.0);
    r.nodes = nodes_;
    r.complete = !cut_;
    r.found = found_;
    if (found_) {
      r.makespan_s = ub_;
      r.cafe = best_cafe_;
      r.start_s = best_start_;
    }
    if (r.complete) r.lower_bound_s = std::max(r.lower_bound_s, ub_);
    return r;
  }

 private:
  const Problem& p_;
  const Bounds& base_;
  const std::function<bool(long long)>& stop_;
  int n_, m_;
  double v_ = 1, unit_ = 0, ub_ = kInf;
  std::vector<std::vector<double>> D_, est0_;
  std::vector<double> x_, dur_;
  // state: per CAFE its last task's end and position; per job placed, times, CAFE
  std::vector<double> T_, P_;
  std::vector<char> used_, placed_;
  std::vector<double> start_, end_;
  std::vector<int> cafe_, order_;  // order_[d]: the job placed at depth d
  double remaining_ = 0;
  long long nodes_ = 0;
  bool cut_ = false, found_ = false;
  std::vector<int> best_cafe_;
  std::vector<double> best_start_;

  /// True when a makespan of `lb` cannot beat the incumbent (by a whole grid unit when known).
  bool hopeless(double lb) const {
    if (!std::isfinite(ub_)) return false;
    const double tol = 1e-9 * std::max(1.0, ub_);
    return unit_ > 0 ? lb > ub_ - unit_ + tol : lb >= ub_ - tol;
  }

  /// Earliest start of job j on CAFE k after the tasks placed so far, none before `floor`.
  double earliest(int j, int k, double floor) const {
    double t = std::max(est0_[j][k], floor);
    for (int q : p_.jobs[j].preds)
      if (placed_[q]) t = std::max(t, end_[q]);
    for (int i = 0; i < n_; ++i) {
      if (!used_[i]) continue;
      double lag;
      if (i == k) lag = std::abs(x_[j] - P_[i]) / v_;
      else if (i < k) lag = (D_[i][k] - (x_[j] - P_[i])) / v_;
      else lag = (D_[k][i] - (P_[i] - x_[j])) / v_;
      if (i == k || lag > 1e-12) t = std::max(t, T_[i] + lag);
    }
    return t;
  }

  struct Child {
    double start, bound;
    int j, k;
  };
  // per depth: the start each (job, CAFE) could have had at that node (+inf: not a child there)
  std::vector<std::vector<double>> could_;
  std::vector<int> by_pos_, open_;  // jobs by position; scratch
  std::vector<double> first_, pts_, gaps_, free_, busy_;  // busy_: when each CAFE is free (no floor)
  double gmin_ = kInf;  // least gap between neighbours

  /// True when the last placed job p (on CAFE i) and job c on CAFE k constrain each other in
  /// neither order: different CAFEs, no precedence, no interference lag.
  bool independent(int p, int i, int c, int k) const {
    if (i == k) return false;
    for (int q : p_.jobs[c].preds)
      if (q == p) return false;
    const double lag = i < k ? D_[i][k] - (x_[c] - x_[p]) : D_[k][i] - (x_[p] - x_[c]);
    return lag <= 1e-12;
  }

  /// Bounds over the open jobs by position (first_ holds their earliest starts): the CAFEs'
  /// ranges from where they stand must cover the open positions (together the hull less the
  /// n − 1 largest gaps), which adds travel to the workload; dwells closer together than the
  /// least gap are done one at a time, from the earliest of their starts.
  double spatial_bound() {
    pts_.clear();
    for (int k = 0; k < n_; ++k) pts_.push_back(used_[k] ? P_[k] : p_.x0_m[k]);
    for (int j : by_pos_)
      if (!placed_[j] && (pts_.size() == static_cast<std::size_t>(n_) || x_[j] > pts_.back() + 1e-12))
        pts_.push_back(x_[j]);
    std::sort(pts_.begin(), pts_.end());
    gaps_.clear();
    for (std::size_t i = 1; i < pts_.size(); ++i) gaps_.push_back(pts_[i] - pts_[i - 1]);
    const int holes = std::min<int>(n_ - 1, static_cast<int>(gaps_.size()));
    std::nth_element(gaps_.begin(), gaps_.begin() + holes, gaps_.end(), std::greater<double>());
    double cover = pts_.back() - pts_.front();
    for (int h = 0; h < holes; ++h) cover -= gaps_[h];
    double lb = shared_finish_s(busy_, remaining_ + std::max(0.0, cover) / v_);
    // windows narrower than the least gap, over the open jobs in position order
    std::size_t lo = 0;
    open_.clear();
    for (int j : by_pos_)
      if (!placed_[j]) open_.push_back(j);
    double work = 0, head = kInf;
    for (std::size_t hi = 0; hi < open_.size(); ++hi) {
      work += dur_[open_[hi]];
      while (x_[open_[hi]] - x_[open_[lo]] >= gmin_ - 1e-12) work -= dur_[open_[lo++]];
      if (hi + 1 < open_.size() && x_[open_[hi + 1]] - x_[open_[lo]] < gmin_ - 1e-12) continue;
      head = kInf;
      double tail = kInf;
      for (std::size_t i = lo; i <= hi; ++i) {
        head = std::min(head, first_[open_[i]]);
        tail = std::min(tail, base_.tail_s[open_[i]]);
      }
      lb = std::max(lb, head + work + tail);
    }
    return lb;
  }

  void dfs(int depth, double floor, double makespan) {
    if (cut_) return;
    ++nodes_;
    if ((nodes_ & 255) == 0 && stop_(256)) cut_ = true;
    if (cut_) return;
    if (depth == m_) {
      if (!std::isfinite(ub_) || makespan < ub_ - 1e-9 * std::max(1.0, ub_)) {
        ub_ = makespan;
        found_ = true;
        best_cafe_ = cafe_;
        best_start_ = start_;
      }
      return;
    }
    // the workload over the CAFEs from when each is free (a CAFE that does no more need not be)
    free_.clear();
    busy_.clear();
    for (int k = 0; k < n_; ++k) {
      const double f = used_[k] ? T_[k] : p_.ready_s[k];
      free_.push_back(std::max(floor, f));
      busy_.push_back(f);
    }
    double lb = std::max(makespan, shared_finish_s(free_, remaining_));
    std::vector<Child> kids;
    std::vector<double>& could = could_[depth];
    std::fill(could.begin(), could.end(), kInf);
    const int last = depth > 0 ? order_[depth - 1] : -1;
    for (int j = 0; j < m_ && !hopeless(lb); ++j) {
      if (placed_[j]) continue;
      bool ready = true;
      for (int q : p_.jobs[j].preds) ready = ready && placed_[q];
      double best = kInf, first = kInf;
      for (int k : p_.jobs[j].blocks) {
        const double t = earliest(j, k, floor);
        const double e = t + dur_[j];
        if (e > p_.jobs[j].due_s + 1e-9) continue;
        const double b = e + base_.tail_s[j];
        best = std::min(best, b);
        first = std::min(first, t);
        if (!ready) continue;
        could[static_cast<std::size_t>(j) * n_ + k] = t;
        // the same schedule or a better one comes from placing j before the last job: j is
        // independent of it, could start no later at the node before, and goes first by index
        if (last >= 0 && j < last && independent(last, cafe_[last], j, k) &&
            could_[depth - 1][static_cast<std::size_t>(j) * n_ + k] <= start_[last] + 1e-12)
          continue;
        if (!hopeless(b)) kids.push_back({t, b, j, k});
      }
      // a job whose predecessors are open starts after them: its bound here is still valid
      lb = std::max(lb, best);
      first_[j] = first;
    }
    if (!hopeless(lb)) lb = std::max(lb, spatial_bound());
    if (hopeless(lb)) return;
    std::sort(kids.begin(), kids.end(), [](const Child& a, const Child& b) {
      if (a.start != b.start) return a.start < b.start;
      if (a.bound != b.bound) return a.bound < b.bound;
      return a.j != b.j ? a.j < b.j : a.k < b.k;
    });
    for (const Child& c : kids) {
      if (hopeless(c.bound)) continue;
      // place c
      const double oT = T_[c.k], oP = P_[c.k];
      const char oU = used_[c.k];
      placed_[c.j] = 1;
      cafe_[c.j] = c.k;
      start_[c.j] = c.start;
      end_[c.j] = c.start + dur_[c.j];
      T_[c.k] = end_[c.j];
      P_[c.k] = x_[c.j];
      used_[c.k] = 1;
      remaining_ -= dur_[c.j];
      order_[depth] = c.j;
      dfs(depth + 1, c.start, std::max(makespan, end_[c.j]));
      remaining_ += dur_[c.j];
      T_[c.k] = oT;
      P_[c.k] = oP;
      used_[c.k] = oU;
      placed_[c.j] = 0;
      cafe_[c.j] = -1;
      if (cut_) return;
    }
  }
};

}  // namespace

bool exact_applies(const Problem& p) {
  return p.qcsp_like() && p.n_cafes > 0;
}

double optimum_grid_s(const Problem& p) {
  if (!exact_applies(p)) return 0.0;
  const double u = 1.0;
  auto ok = [&](double x) { return std::isfinite(x) && on_grid(x, u); };
  bool grid = ok(p.engage_delay_s);
  for (int c = 0; c < p.n_cafes && grid; ++c) grid = ok(p.ready_s[c]) && ok(p.x0_m[c] / p.speed_mps);
  for (double g : p.gap_m) grid = grid && ok(g / p.speed_mps);
  for (const Job& j : p.jobs) {
    if (!grid) break;
    grid = ok(j.duration_s) && ok(j.release_s) && ok(j.slot_m[0] / p.speed_mps);
  }
  return grid ? u : 0.0;
}

ExactResult exact_search(const Problem& p, const Bounds& base, double incumbent_s, double lower_bound_s,
                         const std::function<bool(long long nodes)>& stop) {
  if (!exact_applies(p)) {
    ExactResult r;
    r.lower_bound_s = lower_bound_s;
    return r;
  }
  Exact e(p, base, incumbent_s, stop);
  return e.run(lower_bound_s);
}

}  // namespace cafes::engine
