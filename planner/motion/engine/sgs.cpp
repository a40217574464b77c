#include "cafes/planner/motion/engine/sgs.hpp"

#include "cafes/planner/motion/engine/budget.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace cafes::engine {

namespace {
constexpr double kEps = 1e-9;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool less_eps(double a, double b) { return a < b - 1e-9 * std::max(1.0, std::abs(b)); }
}  // namespace

bool better(const Timetable& a, const Timetable& b) {
  if (a.ok != b.ok) return a.ok;
  if (less_eps(a.tardiness_s, b.tardiness_s)) return true;
  if (less_eps(b.tardiness_s, a.tardiness_s)) return false;
  if (less_eps(a.makespan_s, b.makespan_s)) return true;
  if (less_eps(b.makespan_s, a.makespan_s)) return false;
  if (a.switches != b.switches) return a.switches < b.switches;
  return less_eps(a.sum_end_s, b.sum_end_s);
}

std::vector<int> repair_order(const Problem& p, const std::vector<int>& order) {
  const int m = p.n_jobs;
  std::vector<int> rank(m), indeg(m), out;
  out.reserve(m);
  for (int i = 0; i < m; ++i) rank[order[i]] = i;
  bool any = false;
  for (int j = 0; j < m; ++j) {
    indeg[j] = static_cast<int>(p.jobs[j].preds.size());
    any = any || indeg[j] > 0;
  }
  if (!any) return order;
  std::priority_queue<std::pair<int, int>, std::vector<std::pair<int, int>>, std::greater<>> q;
  for (int j = 0; j < m; ++j)
    if (indeg[j] == 0) q.push({rank[j], j});
  while (!q.empty()) {
    const int j = q.top().second;
    q.pop();
    out.push_back(j);
    for (int s : p.jobs[j].succs)
      if (--indeg[s] == 0) q.push({rank[s], s});
  }
  return out;
}

Sgs::Sgs(const Problem& problem) : p_(problem) { tr_.resize(problem.n_cafes); }

void Sgs::reset() {
  for (int c = 0; c < p_.n_cafes; ++c) {
    Track& t = tr_[c];
    t.kt.assign(1, 0.0);
    t.kx.assign(1, p_.x0_m[c]);
    t.T = 0;
    t.P = p_.x0_m[c];
    t.next_cmd = p_.ready_s[c];
    t.last_arr = -1;
    t.last_dir = 0;
    t.cmds.clear();
  }
  moving_.clear();
  max_leg_ = 0;
  clamp_on_.clear();
  next_group_ = 0;
  switches_ = 0;
}

double Sgs::lb_of(int c) const { return std::max(tr_[c].T, tr_[c].next_cmd + p_.engage_delay_s); }

double Sgs::room_bound(int c, double P, double dist, int dir) const {
  const int nb = c + dir;
  if (nb < 0 || nb >= p_.n_cafes) return -kInf;
  const double g = dir > 0 ? p_.gap_m[c] : p_.gap_m[nb];
  const Track& n = tr_[nb];
  const double v = p_.speed_mps;
  const double from = tr_[c].T;
  auto room = [&](double x) { return dir * (x - P) - g; };
  if (room(n.kx.back()) < dist - kEps) return kInf;  // parked in the way: must be pushed first
  const std::size_t K = n.kt.size();
  std::size_t i = std::upper_bound(n.kt.begin(), n.kt.end(), from) - n.kt.begin();
  i = i == 0 ? 0 : i - 1;
  double best = -kInf;
  for (; i + 1 < K; ++i) {
    double a = n.kt[i], b = n.kt[i + 1];
    if (b <= from) continue;
    double ua = room(n.kx[i]), ub = room(n.kx[i + 1]);
    if (a < from && b > a) {
      ua = ua + (ub - ua) * (from - a) / (b - a);
      a = from;
    }
    if (ub < dist - kEps) {
      best = std::max(best, b - ub / v);
    } else if (ua < dist - kEps) {
      const double tc = a + (dist - ua) / (ub - ua) * (b - a);
      best = std::max(best, tc - dist / v);
    }
  }
  return best;
}

double Sgs::resource_delay(double t, double dur, int k, int group) const {
  const int cap = p_.max_clamped;
  const double st = p_.stagger_s;
  if (cap <= 0 && st <= 0) return t;
  for (int guard = 0; guard < 100000; ++guard) {
    bool changed = false;
    if (st > 0) {
      auto it = std::lower_bound(clamp_on_.begin(), clamp_on_.end(), t - st + kEps,
                                 [](const ClampOn& a, double x) { return a.t < x; });
      for (; it != clamp_on_.end() && it->t < t + st - kEps; ++it) {
        if (it->group == group) continue;
        t = it->t + st;
        changed = true;
      }
    }
    if (cap > 0) {
      if (k > cap) return kInf;
      // intervals overlapping [t, t + dur)
      auto& ev = events_;
      ev.clear();
      double first_end = kInf;
      auto from = std::lower_bound(moving_.begin(), moving_.end(), t - max_leg_ - 1.0,
                                   [](const Interval& a, double x) { return a.s < x; });
      for (auto itv = from; itv != moving_.end(); ++itv) {
        const Interval& iv = *itv;
        if (iv.s >= t + dur - kEps) break;
        if (iv.e <= t + kEps) continue;
        ev.push_back({std::max(iv.s, t), +1});
        ev.push_back({std::min(iv.e, t + dur), -1});
        first_end = std::min(first_end, iv.e);
      }
      // the peak is at most the number of intervals: only when that leaves no room, find it
      int peak = static_cast<int>(ev.size() / 2);
      if (peak + k > cap) {
        std::sort(ev.begin(), ev.end());
        int cnt = 0;
        peak = 0;
        for (auto& e : ev) {
          cnt += e.second;
          peak = std::max(peak, cnt);
        }
      }
      if (peak + k > cap) {
        t = std::max(t, first_end);
        changed = true;
      }
    }
    if (!changed) return t;
  }
  return kInf;
}

void Sgs::commit_leg(int c, double t, double dur, double to, int dir, int group, bool merge) {
  Track& tr = tr_[c];
  const double delay = p_.engage_delay_s;
  if (merge) {
    tr.kt.pop_back();
    tr.kx.pop_back();
    if (record_) tr.cmds.pop_back();
    --switches_;
  } else {
    if (tr.kt.back() < t) {
      tr.kt.push_back(t);
      tr.kx.push_back(tr.P);
    }
    if (record_) tr.cmds.push_back({t - delay, dir > 0 ? ClampState::upper : ClampState::lower});
    ++switches_;
    if (p_.stagger_s > 0) {
      ClampOn on{t, group};
      clamp_on_.insert(std::upper_bound(clamp_on_.begin(), clamp_on_.end(), t,
                                        [](double x, const ClampOn& a) { return x < a.t; }),
                       on);
    }
  }
  tr.kt.push_back(t + dur);
  tr.kx.push_back(to);
  if (record_) tr.cmds.push_back({t + dur - delay, ClampState::stationary});
  ++switches_;
  if (p_.max_clamped > 0) {
    max_leg_ = std::max(max_leg_, dur);
    Interval iv{t, t + dur};
    moving_.insert(std::upper_bound(moving_.begin(), moving_.end(), t,
                                    [](double x, const Interval& a) { return x < a.s; }),
                   iv);
  }
  tr.P = to;
  tr.T = std::max(tr.T, t + dur);
  tr.next_cmd = t + dur - delay + p_.switch_time_s;
  tr.last_arr = t + dur;
  tr.last_dir = dir;
}

bool Sgs::push(int nb, double target, int dir) {
  const Track& n = tr_[nb];
  const double minleg = p_.speed_mps * p_.switch_time_s;
  double want = target;
  if (std::abs(want - n.P) < minleg) {
    const double further = n.P + dir * minleg;
    if (further >= p_.lo_m[nb] - kEps && further <= p_.hi_m[nb] + kEps) want = further;
  }
  if (want < p_.lo_m[nb] - kEps || want > p_.hi_m[nb] + kEps) return false;
  double arr;
  return move(nb, want, lb_of(nb), &arr);
}

bool Sgs::ensure_room(int c, double target, int dir) {
  const int nb = c + dir;
  if (nb < 0 || nb >= p_.n_cafes) return true;
  const double g = dir > 0 ? p_.gap_m[c] : p_.gap_m[nb];
  if (dir * (tr_[nb].P - target) >= g - kEps) return true;
  return push(nb, target + dir * g, dir);
}

double Sgs::cap_free_until(double t) const {
  // first time ≥ t at which one more CAFE on the moving strands exceeds the capacity
  const int cap = p_.max_clamped;
  if (cap <= 0) return kInf;
  auto& ev = events_;
  ev.clear();
  auto from = std::lower_bound(moving_.begin(), moving_.end(), t - max_leg_ - 1.0,
                               [](const Interval& a, double x) { return a.s < x; });
  for (auto itv = from; itv != moving_.end(); ++itv) {
    const Interval& iv = *itv;
    if (iv.e <= t + kEps) continue;
    ev.push_back({std::max(iv.s, t), +1});
    ev.push_back({iv.e, -1});
  }
  if (static_cast<int>(ev.size() / 2) + 1 <= cap) return kInf;  // never more than all of them
  std::sort(ev.begin(), ev.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : a.second < b.second;  // ends before starts
  });
  int cnt = 0;
  for (const auto& e : ev) {
    cnt += e.second;
    if (cnt + 1 > cap) return e.first;
  }
  return kInf;
}

bool Sgs::leg(int c, double to, double lb, double* arrival) {
  Track& tr = tr_[c];
  const double d = std::abs(to - tr.P);
  const int dir = to > tr.P ? 1 : -1;
  if (!ensure_room(c, to, dir)) return false;
  const double dur = d / p_.speed_mps;
  const double t_own = std::max(lb, lb_of(c));
  double t = std::max(t_own, room_bound(c, tr.P, d, dir));
  if (!std::isfinite(t)) return false;
  const int group = next_group_++;
  const double t_res = resource_delay(t, dur, 1, group);
  if (!std::isfinite(t_res)) return false;
  if (t_res > t + kEps && p_.max_clamped > 0) {
    // the drive is busy: creep — move now as far as the neighbour and the drive allow,
    // stop, and go on later (each partial leg at least one switch long)
    const double t0 = t_own;
    if (resource_delay(t0, 0.0, 1, group) <= t0 + kEps) {
      const double free_until = cap_free_until(t0);
      double reach = std::min(d, (free_until - t0) * p_.speed_mps);
      // the farthest distance the neighbour ahead allows leaving at t0 (room_bound is monotone)
      double lo = 0, hi = reach;
      if (room_bound(c, tr.P, hi, dir) > t0 + kEps) {
        for (int it = 0; it < 50; ++it) {
          const double mid = 0.5 * (lo + hi);
          (room_bound(c, tr.P, mid, dir) <= t0 + kEps ? lo : hi) = mid;
        }
        reach = lo;
      }
      const double minleg = p_.speed_mps * p_.switch_time_s;
      reach = std::min(reach, d - minleg);  // leave at least one switch-long leg for the rest
      if (reach > 1e-7 && reach + 1e-7 >= minleg && reach < d - 1e-7) {
        reach = std::max(reach, minleg);
        commit_leg(c, t0, reach / p_.speed_mps, tr.P + dir * reach, dir, group, false);
        return leg(c, to, lb_of(c), arrival);
      }
    }
  }
  t = t_res;
  const bool merge = p_.switch_time_s <= 0 && tr.last_dir == dir && std::abs(t - tr.last_arr) <= kEps &&
                     tr.T <= tr.last_arr + kEps && tr.kt.size() >= 2 && tr.kt.back() == tr.last_arr;
  if (merge) t = tr.last_arr;
  commit_leg(c, t, dur, to, dir, group, merge);
  *arrival = t + dur;
  return true;
}

bool Sgs::move(int c, double to, double lb, double* arrival) {
  Track& tr = tr_[c];
  const double d = std::abs(to - tr.P);
  if (d <= kEps) {
    *arrival = tr.T;
    return true;
  }
  if (d / p_.speed_mps + kEps >= p_.switch_time_s) return leg(c, to, lb, arrival);
  // shorter than one switch allows: overshoot and come back, or back off and come
  const int dir = to > tr.P ? 1 : -1;
  const double minleg = p_.speed_mps * p_.switch_time_s;
  const double over = to + dir * minleg, back = tr.P - dir * minleg;
  double mid;
  if (over >= p_.lo_m[c] - kEps && over <= p_.hi_m[c] + kEps)
    mid = over;
  else if (back >= p_.lo_m[c] - kEps && back <= p_.hi_m[c] + kEps)
    mid = back;
  else
    return false;
  double a1;
  if (!leg(c, mid, lb, &a1)) return false;
  return leg(c, to, lb_of(c), arrival);
}

bool Sgs::group_move(const std::vector<int>& members, const std::vector<int>& dirs, double dist, double lb,
                     double* depart) {
  const int k = static_cast<int>(members.size());
  auto inside = [&](int c) { return std::find(members.begin(), members.end(), c) != members.end(); };
  for (int i = 0; i < k; ++i) {
    const int c = members[i];
    if (!inside(c + dirs[i]) && !ensure_room(c, tr_[c].P + dirs[i] * dist, dirs[i])) return false;
  }
  double t = lb;
  for (int i = 0; i < k; ++i) {
    const int c = members[i];
    const double to = tr_[c].P + dirs[i] * dist;
    if (to < p_.lo_m[c] - kEps || to > p_.hi_m[c] + kEps) return false;
    t = std::max(t, lb_of(c));
    if (!inside(c + dirs[i])) t = std::max(t, room_bound(c, tr_[c].P, dist, dirs[i]));
  }
  if (!std::isfinite(t)) return false;
  const double dur = dist / p_.speed_mps;
  const int group = next_group_++;
  t = resource_delay(t, dur, k, group);
  if (!std::isfinite(t)) return false;
  for (int i = 0; i < k; ++i) commit_leg(members[i], t, dur, tr_[members[i]].P + dirs[i] * dist, dirs[i], group, false);
  *depart = t;
  return true;
}

bool Sgs::do_job(int j, int b, double est, bool jit, JobTime& out) {
  const Job& job = p_.jobs[j];
  const int k = job.crew;
  // move the members to their slots: right-movers from the right, then left-movers from the left
  std::vector<int> seq;
  for (int i = k - 1; i >= 0; --i)
    if (job.slot_m[i] > tr_[b + i].P + kEps) seq.push_back(i);
  for (int i = 0; i < k; ++i)
    if (job.slot_m[i] < tr_[b + i].P - kEps) seq.push_back(i);
  for (int i : seq) {
    const int c = b + i;
    double lb = lb_of(c);
    if (jit) lb = std::max(lb, est - p_.travel_s(std::abs(job.slot_m[i] - tr_[c].P)));
    double arr;
    if (!move(c, job.slot_m[i], lb, &arr)) return false;
  }
  double start = est;
  for (int i = 0; i < k; ++i) start = std::max({start, tr_[b + i].T, p_.ready_s[b + i]});
  std::vector<int> members(k);
  for (int i = 0; i < k; ++i) members[i] = b + i;
  out.start_s = start;
  switch (job.kind) {
    case TaskKind::visit:
      out.end_s = out.pick_end_s = out.place_start_s = start + job.duration_s;
      break;
    case TaskKind::carry: {
      out.pick_end_s = start + job.duration_s;
      for (int c : members) tr_[c].T = out.pick_end_s;
      out.place_start_s = out.pick_end_s;
      if (job.move_m > kEps) {
        const int dir = job.slot_to_m[0] > job.slot_m[0] ? 1 : -1;
        double dep;
        if (!group_move(members, std::vector<int>(k, dir), job.move_m, out.pick_end_s, &dep)) return false;
        out.place_start_s = dep + job.move_m / p_.speed_mps;
      }
      out.end_s = out.place_start_s + job.place_duration_s;
      break;
    }
    case TaskKind::mirror: {
      for (int c : members) tr_[c].T = std::max(tr_[c].T, start);
      if (job.move_m > kEps) {
        const int outward = job.slot_to_m[1] - job.slot_to_m[0] > job.slot_m[1] - job.slot_m[0] ? 1 : -1;
        double dep;
        if (!group_move(members, {-outward, outward}, job.move_m, start, &dep)) return false;
        out.start_s = dep;
        out.end_s = dep + job.move_m / p_.speed_mps;
      } else {
        out.end_s = start;
      }
      out.pick_end_s = out.place_start_s = out.end_s;
      break;
    }
  }
  for (int c : members) tr_[c].T = std::max(tr_[c].T, out.end_s);
  return true;
}

void Sgs::begin(bool record) {
  record_ = record;
  reset();
}

Timetable Sgs::run(const Solution& sol, bool jit, bool record) {
  std::vector<int> dummy;
  return run_order(sol, dummy, jit, record);
}

Timetable Sgs::run_order(const Solution& sol, std::vector<int>& order_out, bool jit, bool record) {
  record_ = record;
  reset();
  Timetable out;
  const int m = p_.n_jobs;
  out.jobs.assign(m, {});
  order_out = repair_order(p_, sol.order);
  out.ok = true;
  int since_poll = 0;
  for (int j : order_out) {
    if (budget_ && ++since_poll >= 32) {
      since_poll = 0;
      if (budget_->poll()) {
        out.ok = false;
        out.aborted = true;
        out.makespan_s = kInf;
        return out;
      }
    }
    const Job& job = p_.jobs[j];
    double est = job.release_s;
    for (int q : job.preds) est = std::max(est, out.jobs[q].end_s);
    if (!do_job(j, sol.block[j], est, jit, out.jobs[j])) {
      out.ok = false;
      out.makespan_s = kInf;
      return out;
    }
    const double e = out.jobs[j].end_s;
    out.makespan_s = std::max(out.makespan_s, e);
    out.sum_end_s += e;
    if (e > job.due_s) out.tardiness_s += e - job.due_s;
  }
  out.switches = switches_;
  if (record) {
    out.commands.resize(p_.n_cafes);
    for (int c = 0; c < p_.n_cafes; ++c) out.commands[c] = tr_[c].cmds;
  }
  return out;
}

}  // namespace cafes::engine
