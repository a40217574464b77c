#include "tests/support/brute_force.hpp"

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

bool next_assignment(const qcsp::Instance& inst, std::vector<int>& assign) {
  int i = 0;
  while (i < inst.n && ++assign[i] == inst.cranes) assign[i++] = 0;
  return i < inst.n;
}

double uds_best(const qcsp::Instance& inst) {
  double best = -1;
  std::vector<int> assign(inst.n, 0);
  do {
    for (bool up : {true, false}) {
      const double m = uds_evaluate(inst, assign, up);
      if (m >= 0 && (best < 0 || m < best)) best = m;
    }
  } while (next_assignment(inst, assign));
  return best;
}

}  // namespace cafes::brute

#include <cmath>
#include <stdexcept>
#include <unordered_set>

namespace cafes::brute {

namespace {

struct Tiny {
  int n = 0, m = 0;
  int tau = 0;                        // switch time in half-steps
  int cap = 0;                        // 0 = unlimited
  std::vector<int> ready, lo, hi, x0; // half-units
  std::vector<int> gap;               // gap[c] between c and c+1
  struct T {
    int crew = 1, dur = 0, release = 0;
    std::vector<int> slot;            // member offsets' absolute positions
    std::vector<int> fixed_block;     // empty: any; else one block start
    std::vector<int> preds;
  };
  std::vector<T> tasks;
};

int half(double v) {
  const double h = v * 2;
  if (std::abs(h - std::round(h)) > 1e-9) throw std::invalid_argument("brute force: value not on the half grid");
  return static_cast<int>(std::lround(h));
}

// state packing: per CAFE x (5 bits), v+1 (2 bits), cool-down (3 bits); per task progress (3 bits) + block (2 bits)
struct Codec {
  int n, m;
  std::uint64_t pack(const std::vector<int>& x, const std::vector<int>& v, const std::vector<int>& cd,
                     const std::vector<int>& prog, const std::vector<int>& blk) const {
    std::uint64_t s = 0;
    for (int c = 0; c < n; ++c) s = (s << 10) | (std::uint64_t(x[c]) << 5) | (std::uint64_t(v[c] + 1) << 3) | cd[c];
    for (int j = 0; j < m; ++j) s = (s << 5) | (std::uint64_t(prog[j]) << 2) | blk[j];
    return s;
  }
  void unpack(std::uint64_t s, std::vector<int>& x, std::vector<int>& v, std::vector<int>& cd, std::vector<int>& prog,
              std::vector<int>& blk) const {
    for (int j = m - 1; j >= 0; --j) {
      blk[j] = s & 3;
      prog[j] = (s >> 2) & 7;
      s >>= 5;
    }
    for (int c = n - 1; c >= 0; --c) {
      cd[c] = s & 7;
      v[c] = static_cast<int>((s >> 3) & 3) - 1;
      x[c] = (s >> 5) & 31;
      s >>= 10;
    }
  }
};

}  // namespace

double optimum_makespan(const Scenario& sc, int max_steps) {
  if (std::abs(sc.rig.drive.speed_mps - 1.0) > 1e-12) throw std::invalid_argument("brute force: speed must be 1");
  Tiny P;
  P.n = static_cast<int>(sc.cafes.size());
  P.m = static_cast<int>(sc.tasks.size());
  if (P.n > 3 || P.m > 8) throw std::invalid_argument("brute force: too large");
  P.tau = half(sc.rig.clamp.switch_time_s);
  if (P.tau > 7) throw std::invalid_argument("brute force: switch time too long");
  const int delay = half(sc.rig.clamp.engage_delay_s);
  P.cap = sc.rig.drive.max_clamped ? *sc.rig.drive.max_clamped : 0;
  for (int c = 0; c < P.n; ++c) {
    const CafeSpec& cs = sc.cafes[c];
    P.x0.push_back(half(cs.position_m));
    P.ready.push_back(half(cs.ready_s));
    double lo = sc.rig.travel_min_m, hi = sc.rig.travel_max_m;
    if (cs.has_zone) lo = std::max(lo, cs.zone_min_m), hi = std::min(hi, cs.zone_max_m);
    P.lo.push_back(half(lo));
    P.hi.push_back(half(hi));
    if (P.hi.back() > 31 || P.lo.back() < 0) throw std::invalid_argument("brute force: line too long");
    if (c + 1 < P.n) P.gap.push_back(half(0.5 * (cs.length_m + sc.cafes[c + 1].length_m) + sc.rig.min_gap_m));
  }
  for (const TaskSpec& t : sc.tasks) {
    if (t.kind != TaskKind::visit) throw std::invalid_argument("brute force: visit tasks only");
    Tiny::T tt;
    tt.crew = t.cafes.empty() ? t.crew : static_cast<int>(t.cafes.size());
    tt.dur = half(t.duration_s);
    if (tt.dur > 7 || tt.dur < 1) throw std::invalid_argument("brute force: duration out of range");
    tt.release = half(t.release_s);
    for (int i = 0; i < tt.crew; ++i) tt.slot.push_back(half(t.position_m + (i - (tt.crew - 1) / 2.0) * t.separation_m));
    if (!t.cafes.empty()) tt.fixed_block.push_back(t.cafes[0]);
    tt.preds = t.after;
    P.tasks.push_back(tt);
  }
  const int n = P.n, m = P.m;
  Codec codec{n, m};
  std::vector<int> x(P.x0), v(n, 0), cd(n, 0), prog(m, 0), blk(m, 0);
  std::vector<std::uint64_t> layer{codec.pack(x, v, cd, prog, blk)}, next;
  std::unordered_set<std::uint64_t> seen;
  // precedence needs only "the predecessor is done", which its progress says
  std::vector<int> nv(n), ncd(n), nx(n), nprog(m), nblk(m), busy(n);
  auto all_done = [&](const std::vector<int>& pr) {
    for (int j = 0; j < m; ++j)
      if (pr[j] < P.tasks[j].dur) return false;
    return true;
  };
  if (all_done(prog)) return 0;
  for (int t = 0; t < max_steps; ++t) {
    next.clear();
    seen.clear();
    for (std::uint64_t s : layer) {
      codec.unpack(s, x, v, cd, prog, blk);
      // which CAFEs are locked in a task in progress
      std::fill(busy.begin(), busy.end(), -1);
      for (int j = 0; j < m; ++j)
        if (prog[j] > 0 && prog[j] < P.tasks[j].dur)
          for (int i = 0; i < P.tasks[j].crew; ++i) busy[blk[j] + i] = j;
      // enumerate velocity choices per CAFE
      std::vector<std::vector<std::pair<int, int>>> opts(n);  // (velocity, new cool-down)
      for (int c = 0; c < n; ++c) {
        const int keep_cd = std::max(0, cd[c] - 1);
        opts[c].push_back({v[c], keep_cd});
        if (busy[c] >= 0) continue;  // must stay still while working (v is 0 then)
        const bool may = cd[c] == 0 && t >= P.ready[c] + delay;
        if (!may) continue;
        for (int nvv = -1; nvv <= 1; ++nvv) {
          if (nvv == v[c]) continue;
          if (P.tau > 0 && std::abs(nvv - v[c]) != 1) continue;
          opts[c].push_back({nvv, P.tau > 0 ? P.tau - 1 : 0});
        }
      }
      std::vector<int> pick(n, 0);
      for (;;) {
        bool okm = true;
        int moving = 0;
        for (int c = 0; c < n && okm; ++c) {
          nv[c] = opts[c][pick[c]].first;
          ncd[c] = opts[c][pick[c]].second;
          nx[c] = x[c] + nv[c];
          if (nx[c] < P.lo[c] || nx[c] > P.hi[c]) okm = false;
          if (nv[c] != 0) ++moving;
        }
        if (okm && P.cap > 0 && moving > P.cap) okm = false;
        for (int c = 0; okm && c + 1 < n; ++c)
          if (nx[c + 1] - nx[c] < P.gap[c]) okm = false;
        if (okm) {
          // task work during this step
          nprog = prog;
          nblk = blk;
          std::vector<int> worker(n, -1);
          bool okw = true;
          for (int j = 0; j < m && okw; ++j)
            if (prog[j] > 0 && prog[j] < P.tasks[j].dur) {
              for (int i = 0; i < P.tasks[j].crew; ++i) {
                const int c = blk[j] + i;
                if (nv[c] != 0) okw = false;
                worker[c] = j;
              }
              nprog[j] = prog[j] + 1;
            }
          if (okw) {
            // choose new tasks to start, recursively over the jobs
            std::function<void(int)> rec = [&](int j) {
              if (j == m) {
                const std::uint64_t key = codec.pack(nx, nv, ncd, nprog, nblk);
                if (seen.insert(key).second) next.push_back(key);
                return;
              }
              rec(j + 1);  // do not start j now
              const Tiny::T& T = P.tasks[j];
              if (prog[j] != 0 || t < T.release) return;
              for (int q : T.preds)
                if (prog[q] < P.tasks[q].dur) return;
              for (int b = 0; b + T.crew <= n; ++b) {
                if (!T.fixed_block.empty() && T.fixed_block[0] != b) continue;
                bool fits = true;
                for (int i = 0; i < T.crew && fits; ++i) {
                  const int c = b + i;
                  fits = worker[c] < 0 && nv[c] == 0 && x[c] == T.slot[i] && t >= P.ready[c];
                }
                if (!fits) continue;
                for (int i = 0; i < T.crew; ++i) worker[b + i] = j;
                nprog[j] = 1;
                nblk[j] = b;
                rec(j + 1);
                nprog[j] = 0;
                nblk[j] = 0;
                for (int i = 0; i < T.crew; ++i) worker[b + i] = -1;
              }
            };
            rec(0);
          }
        }
        int c = 0;
        while (c < n && ++pick[c] == static_cast<int>(opts[c].size())) pick[c++] = 0;
        if (c == n) break;
      }
    }
    for (std::uint64_t s : next) {
      codec.unpack(s, x, v, cd, prog, blk);
      if (all_done(prog)) return (t + 1) / 2.0;
    }
    layer.swap(next);
    if (layer.empty()) return -1;
  }
  return -1;
}

}  // namespace cafes::brute
