#include "cafes/planner/motion/engine/bounds.hpp"

#include "cafes/planner/motion/engine/exact.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>

namespace cafes::engine {

namespace {

constexpr double kEps = 1e-9;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> processing(const Problem& p) {
  std::vector<double> proc(p.n_jobs);
  for (int j = 0; j < p.n_jobs; ++j) proc[j] = p.processing_s(p.jobs[j]);
  return proc;
}

bool solo_visit(const Job& job) { return job.kind == TaskKind::visit && job.crew == 1; }

/// The single-CAFE visits along the line, for the bounds on dwells closer than the least gap.
struct SoloLine {
  double gmin = kInf;            ///< the least CAFE gap, m
  std::vector<int> solo;         ///< the visits by position (ties: by index)
  std::vector<double> xs, pre;   ///< their positions, m; prefix sums of their processing, s (size + 1)
};

/// False (nothing to bound) without such visits or without a positive least gap.
bool solo_line(const Problem& p, SoloLine& line) {
  for (double g : p.gap_m) line.gmin = std::min(line.gmin, g);
  if (p.n_jobs == 0 || p.n_cafes == 0 || !(line.gmin > kEps) || !std::isfinite(line.gmin)) return false;
  for (int j = 0; j < p.n_jobs; ++j)
    if (solo_visit(p.jobs[j])) line.solo.push_back(j);
  if (line.solo.empty()) return false;
  std::sort(line.solo.begin(), line.solo.end(), [&](int x, int y) {
    return p.jobs[x].slot_m[0] != p.jobs[y].slot_m[0] ? p.jobs[x].slot_m[0] < p.jobs[y].slot_m[0] : x < y;
  });
  line.pre.assign(line.solo.size() + 1, 0.0);
  for (std::size_t i = 0; i < line.solo.size(); ++i) {
    line.xs.push_back(p.jobs[line.solo[i]].slot_m[0]);
    line.pre[i + 1] = line.pre[i] + p.processing_s(p.jobs[line.solo[i]]);
  }
  return true;
}

/// `stop`, sticky: once it has said stop it is not asked again.
class Stopper {
 public:
  explicit Stopper(const BoundStop& stop) : stop_(stop) {}
  bool operator()() { return hit_ || (stop_ && (hit_ = stop_())); }

 private:
  const BoundStop& stop_;
  bool hit_ = false;
};

/// Range minimum over a fixed array (sparse table): O(1) queries.
class RangeMin {
 public:
  explicit RangeMin(std::vector<double> v) {
    t_.push_back(std::move(v));
    for (std::size_t w = 1; 2 * w <= t_[0].size(); w *= 2) {
      const std::vector<double>& prev = t_.back();
      std::vector<double> next(prev.size() - w);
      for (std::size_t i = 0; i < next.size(); ++i) next[i] = std::min(prev[i], prev[i + w]);
      t_.push_back(std::move(next));
    }
  }
  /// min over [lo, hi], lo <= hi.
  double min(std::size_t lo, std::size_t hi) const {
    std::size_t k = 0;
    while ((std::size_t{2} << k) <= hi - lo + 1) ++k;
    return std::min(t_[k][lo], t_[k][hi + 1 - (std::size_t{1} << k)]);
  }

 private:
  std::vector<std::vector<double>> t_;
};

/// The shortest walk from `start` that visits every point of [lo, hi] ∋ start, m.
double walk_m(double lo, double hi, double start) {
  lo = std::min(lo, start);
  hi = std::max(hi, start);
  return (hi - lo) + std::min(start - lo, hi - start);
}

/// Least moving time, outside carries and mirrors, of CAFEs a..c to stand at each of the
/// positions `pts` (any order, made distinct and sorted here): each position that is no start
/// needs an arrival, a stretch of motion of at least the switch time, unless a carry's or
/// mirror's move ends there (at most `moved_in` such arrivals). With no such moves
/// (`moved_in` = 0) also the distance: the ranges cover the positions and the starts, together
/// at least the hull minus the c − a largest gaps.
double cover_travel_s(const Problem& p, int a, int c, std::vector<double>& pts, int moved_in = 0) {
  if (pts.empty()) return 0.0;
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end(), [](double x, double y) { return std::abs(x - y) <= kEps; }), pts.end());
  int legs = static_cast<int>(pts.size()) - moved_in;
  for (int k = a; k <= c; ++k)
    if (std::binary_search(pts.begin(), pts.end(), p.x0_m[k], [](double x, double y) { return x < y - kEps; })) --legs;
  legs = std::max(0, legs);
  if (moved_in > 0) return legs * p.switch_time_s;
  std::vector<double> all = pts;
  for (int k = a; k <= c; ++k) all.push_back(p.x0_m[k]);
  std::sort(all.begin(), all.end());
  std::vector<double> gaps;
  for (std::size_t i = 1; i < all.size(); ++i) gaps.push_back(all[i] - all[i - 1]);
  const int holes = std::min<int>(c - a, static_cast<int>(gaps.size()));
  std::nth_element(gaps.begin(), gaps.begin() + holes, gaps.end(), std::greater<double>());
  double dist = all.back() - all.front();
  for (int h = 0; h < holes; ++h) dist -= gaps[h];
  return std::max(std::max(0.0, dist) / p.speed_mps, legs * p.switch_time_s);
}

/// One machine, at most 16 jobs, exact over all orders: job a starts no earlier than
/// start_lb[a] (first[a] when it comes first), after its predecessors (bit masks), and
/// setup[a][b] after the end of a when b follows it. D[S][last] = the earliest end of the
/// jobs S done with `last` last. The bound is the largest over tail thresholds t of
/// (earliest end of the jobs with tail ≥ t) + t.
struct Machine {
  std::vector<double> first, start_lb, proc, tail;
  std::vector<std::vector<double>> setup;
  std::vector<unsigned> preds;
};

double one_machine_bound(const Machine& mc) {
  const int k = static_cast<int>(mc.proc.size());
  if (k == 0) return 0.0;
  const unsigned full = (1u << k) - 1;
  std::vector<double> D((std::size_t{1} << k) * k, kInf);
  for (int a = 0; a < k; ++a)
    if (mc.preds[a] == 0) D[(std::size_t{1} << a) * k + a] = mc.first[a] + mc.proc[a];
  for (unsigned S = 1; S <= full; ++S)
    for (int a = 0; a < k; ++a) {
      const double t = D[std::size_t{S} * k + a];
      if (!(S >> a & 1u) || t == kInf) continue;
      for (int b = 0; b < k; ++b) {
        if (S >> b & 1u || (mc.preds[b] & ~S) != 0) continue;
        double& e = D[std::size_t{S | (1u << b)} * k + b];
        e = std::min(e, std::max(mc.start_lb[b], t + mc.setup[a][b]) + mc.proc[b]);
      }
    }
  double lb = 0;
  for (int i = 0; i < k; ++i) {
    const double t = mc.tail[i];
    unsigned S = 0;
    for (int a = 0; a < k; ++a)
      if (mc.tail[a] >= t) S |= 1u << a;
    double end = kInf;
    for (int a = 0; a < k; ++a)
      if (S >> a & 1u) end = std::min(end, D[std::size_t{S} * k + a]);
    if (std::isfinite(end)) lb = std::max(lb, end + t);
  }
  return lb;
}

/// At least one_machine_bound(mc), cheaply: every job ends by the latest earliest start + all
/// the processing + the largest setup before each job but the first, and no tail is longer than
/// the longest.
double one_machine_ceiling(const Machine& mc) {
  const int k = static_cast<int>(mc.proc.size());
  if (k == 0) return 0.0;
  double start = 0, work = 0, setup = 0, tail = 0;
  for (int a = 0; a < k; ++a) {
    start = std::max({start, mc.first[a], mc.start_lb[a]});
    work += mc.proc[a];
    tail = std::max(tail, mc.tail[a]);
    for (int b = 0; b < k; ++b)
      if (a != b) setup = std::max(setup, mc.setup[a][b]);
  }
  return start + work + (k - 1) * setup + tail;
}

}  // namespace

double workload_bound(const Problem& p) {
  const int m = p.n_jobs, n = p.n_cafes;
  if (m == 0 || n == 0) return 0.0;
  const std::vector<double> proc = processing(p);
  std::vector<int> bmin(m), bmax(m);
  for (int j = 0; j < m; ++j) bmin[j] = p.jobs[j].blocks.front(), bmax[j] = p.jobs[j].blocks.back();
  // W[a][c]: member-time of what CAFEs a..c must do. The least share a job takes from [a, c]
  // over its blocks is unimodal in the block, so it is at the first or the last block.
  // Crew-1 jobs count when bmin ≥ a and bmax ≤ c: a 2-D dominance sum.
  std::vector<std::vector<double>> W(n, std::vector<double>(n, 0.0));
  // the travel term: per leftmost member, the positions a member must be brought to (visit and
  // pick slots; a mirror's are left out) and the rightmost CAFE that may be that member
  struct Stand {
    double x_m;
    int hi;
  };
  std::vector<std::vector<Stand>> stand_at(n);
  std::vector<int> moving;  // carries and mirrors: their moves may end at such a position
  for (int j = 0; j < m; ++j) {
    const Job& job = p.jobs[j];
    if (job.crew == 1) W[bmin[j]][bmax[j]] += proc[j];
    if (job.kind != TaskKind::mirror)
      for (int i = 0; i < job.crew; ++i) stand_at[bmin[j]].push_back({job.slot_m[i], bmax[j] + job.crew - 1});
    if (job.move_m > kEps) moving.push_back(j);
  }
  for (int lo = n - 1; lo >= 0; --lo)
    for (int hi = 0; hi < n; ++hi) {
      double v = W[lo][hi];
      if (lo + 1 < n) v += W[lo + 1][hi];
      if (hi > 0) v += W[lo][hi - 1];
      if (lo + 1 < n && hi > 0) v -= W[lo + 1][hi - 1];
      W[lo][hi] = v;
    }
  for (int j = 0; j < m; ++j) {
    const Job& job = p.jobs[j];
    const int k = job.crew;
    if (k == 1) continue;
    auto ov = [&](int blk, int a, int c) { return std::max(0, std::min(c, blk + k - 1) - std::max(a, blk) + 1); };
    for (int a = 0; a <= std::min(n - 1, bmin[j] + k - 1); ++a)
      for (int c = std::max(a, bmax[j]); c < n; ++c) {
        const int least = std::min(ov(bmin[j], a, c), ov(bmax[j], a, c));
        if (least > 0) W[a][c] += least * proc[j];
      }
  }
  // the travel term sorts positions per interval: within a work budget, the whole line
  // first, then the intervals from the shortest
  long long travel_work = 0;
  constexpr long long kTravelWork = 20'000'000;
  std::vector<double> pts;
  auto travel = [&](int a, int c) {
    if (travel_work >= kTravelWork) return 0.0;
    pts.clear();
    for (int lo = a; lo <= c; ++lo)
      for (const Stand& s : stand_at[lo])
        if (s.hi <= c) pts.push_back(s.x_m);
    // the members of carries and mirrors that may be among a..c: of each, at most its crew, the
    // CAFEs of a..c and those of a..c its blocks span
    int moved_in = 0;
    for (int j : moving) {
      const int k = p.jobs[j].crew, span = std::min(c, bmax[j] + k - 1) - std::max(a, bmin[j]) + 1;
      moved_in += std::max(0, std::min({k, c - a + 1, span}));
    }
    travel_work += static_cast<long long>(pts.size() + moving.size()) + 1;
    return cover_travel_s(p, a, c, pts, moved_in);
  };
  std::vector<std::pair<int, int>> intervals;
  intervals.push_back({0, n - 1});
  for (int len = 1; len < n; ++len)
    for (int a = 0; a + len <= n; ++a) intervals.push_back({a, a + len - 1});
  double lb = 0;
  std::vector<double> ready;
  for (const auto& [a, c] : intervals) {
    const double work = W[a][c];
    if (work <= 0) continue;
    ready.assign(p.ready_s.begin() + a, p.ready_s.begin() + c + 1);
    lb = std::max(lb, shared_finish_s(ready, work + travel(a, c)));
  }
  return lb;
}

double interference_bound(const Problem& p, const Bounds& base, double floor_s, const BoundStop& stop) {
  const int n = p.n_cafes;
  SoloLine line;
  if (!solo_line(p, line)) return floor_s;
  const double gmin = line.gmin;
  const std::vector<int>& solo = line.solo;
  const std::vector<double>& xs = line.xs;
  const std::vector<double>& pre = line.pre;
  Stopper stopped(stop);
  const std::size_t q = solo.size();
  std::vector<double> heads(q), tails(q);
  for (std::size_t i = 0; i < q; ++i) {
    heads[i] = base.head_s[solo[i]];
    tails[i] = base.tail_s[solo[i]];
  }
  const RangeMin hmin(heads), tmin(tails);
  // the lag between two dwells d apart (d < gmin): the same CAFE travels from rest to rest;
  // another CAFE stands at least gmin from the first dwell while it lasts and must close gmin − d
  auto setup = [&](double d) { return d <= kEps ? 0.0 : std::min(p.travel_s(d), (gmin - d) / p.speed_mps); };
  // least spanning tree of the setups over the distinct positions of a window (at most 32)
  std::vector<double> dist;
  auto tree = [&](std::size_t lo, std::size_t hi) {
    std::vector<double> ys;
    for (std::size_t i = lo; i <= hi; ++i)
      if (ys.empty() || xs[i] - ys.back() > kEps) ys.push_back(xs[i]);
    if (ys.size() < 2 || ys.size() > 32) return 0.0;
    const std::size_t k = ys.size();
    dist.assign(k, kInf);
    std::vector<char> in(k, 0);
    dist[0] = 0;
    double total = 0;
    for (std::size_t it = 0; it < k; ++it) {
      std::size_t u = k;
      for (std::size_t v = 0; v < k; ++v)
        if (!in[v] && (u == k || dist[v] < dist[u])) u = v;
      in[u] = 1;
      total += dist[u];
      for (std::size_t v = 0; v < k; ++v)
        if (!in[v]) dist[v] = std::min(dist[v], setup(std::abs(ys[v] - ys[u])));
    }
    return total;
  };
  // a window of at most 12 dwells: exact over their orders, with heads, tails, precedence (its
  // machine; evaluated when it may raise the bound and there is time)
  auto window_machine = [&](std::size_t lo, std::size_t hi) {
    const int k = static_cast<int>(hi - lo + 1);
    Machine mc;
    mc.setup.assign(k, std::vector<double>(k, 0.0));
    mc.preds.assign(k, 0);
    for (int a = 0; a < k; ++a) {
      const int j = solo[lo + a];
      mc.first.push_back(std::max(heads[lo + a], p.jobs[j].release_s));
      mc.start_lb.push_back(mc.first.back());
      mc.proc.push_back(pre[lo + a + 1] - pre[lo + a]);
      mc.tail.push_back(tails[lo + a]);
      for (int b = 0; b < k; ++b) {
        mc.setup[a][b] = setup(std::abs(xs[lo + b] - xs[lo + a]));
        for (int q : p.jobs[j].preds)
          if (q == solo[lo + b]) mc.preds[a] |= 1u << b;
      }
    }
    return mc;
  };
  double lb = floor_s;
  const int kmax = std::min(n, 16);
  for (int K = 1; K <= kmax; ++K) {
    const double width = K * gmin;  // positions closer than this hold at most K CAFEs at once
    std::size_t lo = 0;
    for (std::size_t hi = 0; hi < q; ++hi) {
      if (hi % 4096 == 0 && stopped()) return lb;  // every window's bound holds on its own
      while (xs[hi] - xs[lo] >= width - kEps) ++lo;
      // evaluate each maximal window once (the next position would shift it)
      if (hi + 1 < q && xs[hi + 1] - xs[lo] < width - kEps) continue;
      const double work = pre[hi + 1] - pre[lo];
      if (K == 1 && hi - lo < 12) {
        const Machine mc = window_machine(lo, hi);
        if (one_machine_ceiling(mc) > lb && !stopped()) lb = std::max(lb, one_machine_bound(mc));
        continue;
      }
      const double setups = K == 1 ? tree(lo, hi) : 0.0;
      lb = std::max(lb, hmin.min(lo, hi) + work / K + setups + tmin.min(lo, hi));
    }
  }
  return lb;
}

double window_split_bound(const Problem& p, const Bounds& base, double floor_s, const BoundStop& stop) {
  const int n = p.n_cafes;
  SoloLine line;
  if (n < 2 || !solo_line(p, line)) return floor_s;
  Stopper stopped(stop);
  const std::size_t q = line.solo.size();
  std::vector<double> offset(n, 0.0);  // offset[k]: Σ gaps left of CAFE k
  for (int k = 1; k < n; ++k) offset[k] = offset[k - 1] + p.gap_m[k - 1];
  auto arrive = [&](int c, double d) { return d > kEps ? p.ready_s[c] + p.engage_delay_s + p.travel_s(d) : 0.0; };
  // a segment: CAFE k serving the window at position x
  struct Seg {
    int pos, k;
    double head;
  };
  constexpr int kMaxPositions = 3, kMaxDepth = 6;  // segments in a pattern: as many as kMaxPatterns allow
  constexpr double kMaxPatterns = 1.0e6;
  constexpr int kMaxKinds = 96;  // segments of a window (positions × CAFEs that may serve them)
  double lb = floor_s;
  std::size_t lo = 0;
  for (std::size_t hi = 0; hi < q; ++hi) {
    if (hi % 256 == 0 && stopped()) return lb;  // every window's bound holds on its own
    while (line.xs[hi] - line.xs[lo] >= line.gmin - kEps) ++lo;
    if (hi + 1 < q && line.xs[hi + 1] - line.xs[lo] < line.gmin - kEps) continue;  // each maximal window once
    // its positions, their work, the least head and tail of their tasks; the work on either side
    std::vector<double> px, pw, phead, ptail;
    std::vector<std::vector<char>> allowed;
    for (std::size_t i = lo; i <= hi; ++i) {
      const int j = line.solo[i];
      if (px.empty() || line.xs[i] - px.back() > kEps) {
        px.push_back(line.xs[i]);
        pw.push_back(0);
        phead.push_back(kInf);
        ptail.push_back(kInf);
        allowed.emplace_back(n, 0);
      }
      pw.back() += p.processing_s(p.jobs[j]);
      phead.back() = std::min(phead.back(), base.head_s[j]);
      ptail.back() = std::min(ptail.back(), base.tail_s[j]);
      for (int b : p.jobs[j].blocks) allowed.back()[b] = 1;
    }
    const int np = static_cast<int>(px.size());
    int kinds = 0;
    for (const auto& a : allowed) kinds += static_cast<int>(std::count(a.begin(), a.end(), 1));
    if (np > kMaxPositions || kinds > kMaxKinds || kinds == 0) continue;
    const double work = line.pre[hi + 1] - line.pre[lo];
    const double left = line.pre[lo], right = line.pre[q] - line.pre[hi + 1];
    // the segments that may serve it, each with the earliest time it can begin: its tasks' heads,
    // the CAFE's arrival, every other CAFE's making room (those below to x − D, above to x + D)
    auto head = [&](int a, int k) {
      double h = std::max({phead[a], p.ready_s[k], arrive(k, std::abs(p.x0_m[k] - px[a]))});
      for (int i = 0; i < n; ++i) {
        if (i == k) continue;
        const double room = i < k ? p.x0_m[i] - (px[a] - (offset[k] - offset[i])) : px[a] + (offset[i] - offset[k]) - p.x0_m[i];
        if (room > kEps) h = std::max(h, arrive(i, room));
      }
      return h;
    };
    double tmin = kInf;
    for (double t : ptail) tmin = std::min(tmin, t);
    // cheap first: the bound is at most the window's work + one segment's head + kMaxDepth of its
    // setups + the least tail (what a schedule with more segments needs at least)
    {
      const int k0 = static_cast<int>(std::find(allowed[0].begin(), allowed[0].end(), 1) - allowed[0].begin());
      const double s0 = np > 1 && allowed[1][k0] ? p.travel_s(px[1] - px[0]) : kInf;
      if (work + head(0, k0) + kMaxDepth * s0 + tmin <= lb + kEps) continue;
    }
    std::vector<Seg> segs;
    for (int a = 0; a < np; ++a)
      for (int k = 0; k < n; ++k)
        if (allowed[a][k]) segs.push_back({a, k, head(a, k)});
    const int ns = static_cast<int>(segs.size());  // = kinds
    // the CAFEs that can ever stand where the side work is (their reach, lo_m / hi_m): in all, and
    // per segment kind those below / above the serving CAFE
    const double near_left = lo > 0 ? line.xs[lo - 1] : -kInf, near_right = hi + 1 < q ? line.xs[hi + 1] : kInf;
    auto reaches = [&](int i, int side) { return side == 0 ? p.lo_m[i] <= near_left + kEps : p.hi_m[i] >= near_right - kEps; };
    int side_cafes[2] = {0, 0};
    for (int i = 0; i < n; ++i)
      for (int side = 0; side < 2; ++side) side_cafes[side] += reaches(i, side);
    std::vector<int> side_count[2] = {std::vector<int>(ns, 0), std::vector<int>(ns, 0)};
    // the least time the window stands idle between two segments: the same CAFE moves from rest
    // to rest; another CAFE comes from at least the gap between them away from the first position
    std::vector<double> setup(static_cast<std::size_t>(ns) * ns, 0.0);
    double smin = kInf, hmin = kInf;
    for (int u = 0; u < ns; ++u) {
      hmin = std::min(hmin, segs[u].head);
      for (int i = 0; i < n; ++i)
        if (i != segs[u].k) side_count[i < segs[u].k ? 0 : 1][u] += reaches(i, i < segs[u].k ? 0 : 1);
      for (int w = 0; w < ns; ++w) {
        if (u == w) continue;
        const Seg &a = segs[u], &b = segs[w];
        const double xa = px[a.pos], xb = px[b.pos];
        double t;
        if (a.k == b.k) t = p.travel_s(std::abs(xb - xa));
        else if (b.k > a.k) t = std::max(0.0, (offset[b.k] - offset[a.k]) - (xb - xa)) / p.speed_mps;
        else t = std::max(0.0, (offset[a.k] - offset[b.k]) - (xa - xb)) / p.speed_mps;
        setup[static_cast<std::size_t>(u) * ns + w] = t;
        smin = std::min(smin, t);
      }
    }
    if (!(smin > kEps)) continue;
    int depth = 1;
    while (depth < kMaxDepth && std::pow(static_cast<double>(ns), depth + 1) <= kMaxPatterns) ++depth;
    // a schedule with more segments stands idle at least that many setups
    const double more = work + hmin + depth * smin + tmin;
    if (more <= lb + kEps) continue;
    // the least makespan over the patterns of at most `depth` segments: the window idle for the
    // first head, the setups and the last tail; the side work done by the CAFEs on its side while
    // the window is served (k below, n − 1 − k above the serving CAFE k) or by any while it is idle
    double best = more;
    bool cut = false;  // stopped: this window's least is not known, so it does not count
    long long patterns = 0;
    std::vector<int> pat;
    std::vector<double> kmin(np), kmax(np);
    std::vector<int> most(np);
    std::function<void(double)> extend = [&](double idle) {
      if (cut || (++patterns % 4096 == 0 && stopped())) {
        cut = true;
        return;
      }
      if (!pat.empty()) {
        // every position served
        std::fill(kmin.begin(), kmin.end(), kInf);
        std::fill(kmax.begin(), kmax.end(), -kInf);
        for (int u : pat) {
          kmin[segs[u].pos] = std::min(kmin[segs[u].pos], static_cast<double>(segs[u].k));
          kmax[segs[u].pos] = std::max(kmax[segs[u].pos], static_cast<double>(segs[u].k));
        }
        bool all = true;
        double fmin = 0, fmax = 0;
        for (int a = 0; a < np; ++a) {
          all = all && kmax[a] >= 0;
          fmin += pw[a] * kmin[a];
          fmax += pw[a] * kmax[a];
        }
        if (all) {
          const double need = idle + ptail[segs[pat.back()].pos];
          // side work left over for the idle time, least over the splits f of the served time
          auto deficit = [&](double f) { return std::max(0.0, left - f) + std::max(0.0, right - ((n - 1) * work - f)); };
          double d = std::min(deficit(fmin), deficit(fmax));
          for (double f : {left, (n - 1) * work - right})
            if (f > fmin && f < fmax) d = std::min(d, deficit(f));
          // each side on its own: what the CAFEs able to reach it can do while the window is served
          // (each position's work with its segment that leaves most of them on that side), the rest
          // by those CAFEs in the idle time
          double lack = 0;
          for (int side = 0; side < 2; ++side) {
            std::fill(most.begin(), most.end(), 0);
            for (int u : pat) most[segs[u].pos] = std::max(most[segs[u].pos], side_count[side][u]);
            double cap = 0;
            for (int a = 0; a < np; ++a) cap += pw[a] * most[a];
            const double rest = (side == 0 ? left : right) - cap;
            if (rest > kEps) lack = std::max(lack, side_cafes[side] > 0 ? rest / side_cafes[side] : kInf);
          }
          best = std::min(best, work + std::max({need, d / n, lack}));
        }
      }
      if (static_cast<int>(pat.size()) == depth) return;
      for (int w = 0; w < ns; ++w) {
        if (!pat.empty() && w == pat.back()) continue;
        const double next = pat.empty() ? segs[w].head : idle + setup[static_cast<std::size_t>(pat.back()) * ns + w];
        if (work + next + tmin >= best) continue;  // cannot lower the least
        pat.push_back(w);
        extend(next);
        pat.pop_back();
      }
    };
    extend(0.0);
    if (cut) return lb;
    lb = std::max(lb, best);
  }
  return lb;
}

double sequence_bound(const Problem& p, const Bounds& base, double floor_s, const BoundStop& stop) {
  const int m = p.n_jobs, n = p.n_cafes;
  if (m == 0 || n == 0) return floor_s;
  Stopper stopped(stop);
  const std::vector<double> proc = processing(p);
  const double tau = p.switch_time_s, v = p.speed_mps;
  // forced[j]: the CAFEs every eligible block of job j includes
  std::vector<std::vector<int>> forced(m);
  for (int j = 0; j < m; ++j) {
    const Job& job = p.jobs[j];
    for (int c = job.blocks.back(); c < job.blocks.front() + job.crew; ++c) forced[j].push_back(c);
  }
  auto is_forced = [&](int j, int c) { return std::binary_search(forced[j].begin(), forced[j].end(), c); };
  // CAFE c in job j on block b: where it starts and ends, and its direction of motion there
  // (a mirror begins and ends moving; every other task begins and ends with a dwell)
  struct End {
    double x;
    int dir;
  };
  auto start_of = [&](int j, int b, int c) {
    const Job& job = p.jobs[j];
    const int i = c - b;
    const double d = job.slot_to_m[i] - job.slot_m[i];
    return End{job.slot_m[i], job.kind == TaskKind::mirror ? (d > 0) - (d < 0) : 0};
  };
  auto end_of = [&](int j, int b, int c) {
    const Job& job = p.jobs[j];
    const End e = start_of(j, b, c);
    return End{job.slot_to_m[c - b], e.dir};
  };
  // least time between leaving `from` and reaching `to`: from rest to rest travel_s (the
  // short-move manoeuvre); moving at either end the distance over the speed, plus the switch
  // time when the CAFE must reverse (a reversal passes through the stationary cable)
  auto leg = [&](End from, End to) {
    const double d = std::abs(to.x - from.x);
    const int s = d > kEps ? (to.x > from.x ? 1 : -1) : 0;
    if (from.dir == 0 && to.dir == 0) return p.travel_s(d);
    bool reverse = false;
    if (s != 0) reverse = (from.dir != 0 && from.dir != s) || (to.dir != 0 && to.dir != s);
    else reverse = from.dir != 0 && to.dir != 0 && from.dir != to.dir;
    return d / v + (reverse ? tau : 0.0);
  };
  auto blocks_with = [&](int j, int c) {
    std::vector<int> out;
    for (int b : p.jobs[j].blocks)
      if (b <= c && c < b + p.jobs[j].crew) out.push_back(b);
    return out;
  };
  // least setup for CAFE c between the end of job a and the start of job b
  auto member_setup = [&](int c, int a, int b) {
    double t = kInf;
    for (int ba : blocks_with(a, c))
      for (int bb : blocks_with(b, c)) t = std::min(t, leg(end_of(a, ba, c), start_of(b, bb, c)));
    return t;
  };
  // earliest start of job a for CAFE c when a is its first task
  auto member_first = [&](int c, int a) {
    double t = kInf;
    const End rest{p.x0_m[c], 0};
    for (int ba : blocks_with(a, c)) {
      const End e = start_of(a, ba, c);
      const bool moves = std::abs(e.x - rest.x) > kEps || e.dir != 0;
      t = std::min(t, moves ? p.engage_delay_s + leg(rest, e) : 0.0);
    }
    return p.ready_s[c] + t;
  };
  double lb = floor_s;
  for (int c = 0; c < n; ++c) {
    std::vector<int> F;  // the jobs CAFE c must take part in
    for (int j = 0; j < m; ++j)
      if (is_forced(j, c)) F.push_back(j);
    if (F.empty()) continue;
    const int k = static_cast<int>(F.size());
    double sum = 0, min_head = kInf, min_tail = kInf;
    for (int a = 0; a < k; ++a) {
      sum += proc[F[a]];
      min_head = std::min(min_head, base.head_s[F[a]]);
      min_tail = std::min(min_tail, base.tail_s[F[a]]);
    }
    lb = std::max(lb, std::max(p.ready_s[c], min_head) + sum + min_tail);
    if (k > 14) {
      // the shortest walk through the positions (only when no move is part of a task)
      bool moves = false;
      double lo = p.x0_m[c], hi = p.x0_m[c];
      for (int a = 0; a < k; ++a) {
        moves = moves || p.jobs[F[a]].move_m > kEps;
        if (p.jobs[F[a]].blocks.size() == 1) {
          const double x = start_of(F[a], p.jobs[F[a]].blocks[0], c).x;
          lo = std::min(lo, x), hi = std::max(hi, x);
        }
      }
      if (!moves) lb = std::max(lb, p.ready_s[c] + walk_m(lo, hi, p.x0_m[c]) / v + sum + min_tail);
      continue;
    }
    if (stopped()) continue;
    // exact over all orders; the setups are the largest over the CAFEs both tasks need
    Machine mc;
    mc.setup.assign(k, std::vector<double>(k, 0.0));
    mc.preds.assign(k, 0);
    for (int a = 0; a < k; ++a) {
      const int j = F[a];
      mc.proc.push_back(proc[j]);
      mc.tail.push_back(base.tail_s[j]);
      mc.start_lb.push_back(std::max(p.jobs[j].release_s, base.head_s[j]));
      double first = mc.start_lb.back();
      for (int c2 : forced[j]) first = std::max(first, member_first(c2, j));
      mc.first.push_back(first);
      for (int b = 0; b < k; ++b) {
        if (a == b) continue;
        double t = 0;
        for (int c2 : forced[j])
          if (is_forced(F[b], c2)) t = std::max(t, member_setup(c2, j, F[b]));
        mc.setup[a][b] = t;
      }
      for (int q : p.jobs[j].preds)
        for (int b = 0; b < k; ++b)
          if (F[b] == q) mc.preds[a] |= 1u << b;
    }
    if (one_machine_ceiling(mc) > lb) lb = std::max(lb, one_machine_bound(mc));
  }
  return lb;
}

double drive_bound(const Problem& p) {
  if (p.max_clamped <= 0 || p.n_cafes == 0) return 0.0;
  double task_moves = 0;
  for (const Job& job : p.jobs)
    if (job.move_m > kEps)
      task_moves += job.crew * (job.kind == TaskKind::carry ? p.travel_s(job.move_m) : job.move_m / p.speed_mps);
  double line = 0;
  if (task_moves <= 0) {
    // single-CAFE visits any CAFE may serve, or only some: the whole line covers them all
    std::vector<double> pts;
    for (const Job& job : p.jobs)
      if (solo_visit(job)) pts.push_back(job.slot_m[0]);
    line = cover_travel_s(p, 0, p.n_cafes - 1, pts);
  }
  return std::max(task_moves, line) / p.max_clamped;
}

namespace {

/// The assignment relaxation with the dwells divisible, for any number of CAFEs and any tasks:
/// every member's dwell becomes work at its slot that any CAFE whose range covers it may do
/// (crews split, carries' pick and place apart, precedence and releases dropped; a carry's or
/// mirror's move is motion, counted by the walk). For ordered ranges the lowest CAFE first takes
/// the work in position order (an exchange argument shows this fills every feasible
/// assignment), so a dynamic programme over the CAFEs, their range ends and the work served so
/// far decides a makespan; bisection finds the least one.
///
/// Range ends are taken from a candidate set per CAFE (its start, the work positions and the
/// starts shifted by the gaps to it, thinned evenly when there are many). A true range [L, R] is represented by L' = the
/// least candidate ≥ L and R' = the largest ≤ R, which can only shorten the walk; what it must
/// cover and the order on the line are then only required as far as they follow: the work up to
/// the candidate before L' is served below it, the work it serves lies before the candidate after
/// R', and the ends of the CAFE below satisfy L'_{k−1} ≤ up(L'_k − g) and R'_{k−1} ≤ next(R'_k) − g.
/// With every work position a candidate this is the exact relaxation.
///
/// `couple` adds what the crews ask of the ranges: the members of a crew are neighbours, so the
/// two slots s1 < s2 of neighbouring members lie in the ranges of some CAFEs k and k + 1. With
/// ordered ranges that fails exactly when (a) a range lies strictly between them (L > s1 and
/// R < s2), or (b) one CAFE k alone covers both, k − 1 does not reach s1 (R_{k−1} < s1) and
/// k + 1 does not reach s2 (L_{k+1} > s2). (a) is a rule on one CAFE's ends; for (b) the
/// programme carries, per state of CAFE k, the least s2 of the crews it leaves open (those it
/// covers whose s1 lies above R_{k−1}), which L_{k+1} must not exceed. The candidates are then
/// the unthinned work positions and starts: every slot is one, so what a true range covers and
/// how it lies against each slot is what its representative says.
///
/// The bisection starts from `floor_s` (a valid bound, so the result is one even when the
/// relaxation is weaker) and, on `stop`, ends with the makespan it has shown infeasible.
double sweep_bound(const Problem& p, double max_pairs, double floor_s, Stopper& stopped, bool couple) {
  const int n = p.n_cafes, m = p.n_jobs;
  std::vector<std::pair<double, double>> work;  // (position, dwell) by position
  struct Pair {
    double s1, s2;  ///< slots of neighbouring members, s1 < s2
  };
  std::vector<Pair> pairs;
  for (int j = 0; j < m; ++j) {
    const Job& job = p.jobs[j];
    for (int i = 0; i < job.crew; ++i) {
      work.push_back({job.slot_m[i], job.duration_s});
      if (job.place_duration_s > 0) work.push_back({job.slot_to_m[i], job.place_duration_s});
      if (couple && i + 1 < job.crew) {
        pairs.push_back({job.slot_m[i], job.slot_m[i + 1]});
        if (job.place_duration_s > 0) pairs.push_back({job.slot_to_m[i], job.slot_to_m[i + 1]});
      }
    }
  }
  if (work.empty() || stopped() || (couple && pairs.empty())) return floor_s;
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.s1 < b.s1; });
  std::sort(work.begin(), work.end());
  std::vector<double> xs, cum{0.0};
  for (const auto& [x, d] : work) {
    if (!xs.empty() && x - xs.back() <= kEps) cum.back() += d;
    else xs.push_back(x), cum.push_back(cum.back() + d);
  }
  const double total = cum.back();
  if (total <= 0) return floor_s;
  auto served_below = [&](double x) {  // work strictly left of x
    return cum[std::lower_bound(xs.begin(), xs.end(), x - kEps) - xs.begin()];
  };
  auto served_upto = [&](double x) {  // work at or left of x
    return cum[std::upper_bound(xs.begin(), xs.end(), x + kEps) - xs.begin()];
  };
  // the work positions and the starts, shifted by the gaps to the CAFEs they bound (where the
  // order on the line pushes a range end): with all of them the relaxation is exact
  std::vector<double> pts = xs;
  pts.insert(pts.end(), p.x0_m.begin(), p.x0_m.end());
  std::vector<double> offset(n, 0.0);  // offset[k]: Σ gaps left of CAFE k
  for (int k = 1; k < n; ++k) offset[k] = offset[k - 1] + p.gap_m[k - 1];
  auto unique_sorted = [](std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end(), [](double a, double b) { return std::abs(a - b) <= kEps; }), v.end());
  };
  // at most max_pairs pairs of ends in all (each bisection step visits them)
  const double pairs_per_cafe = max_pairs / n;
  std::vector<std::vector<double>> Ls(n), Rs(n);  // ascending, without x0_k
  // candidates from the CAFEs at most `within` places away (n: all, exact; 0: the work positions);
  // false when they do not fit (for within > 0 as soon as one CAFE's do not, or on stop)
  auto candidates = [&](int within) {
    bool fits = true;
    for (int k = 0; k < n; ++k) {
      if (within > 0 && (!fits || stopped())) return false;
      Ls[k].clear();
      Rs[k].clear();
      for (double x : within > 0 ? pts : xs)
        for (int j = std::max(0, k - within); j <= std::min(n - 1, k + within); ++j) {
          const double y = x + offset[k] - offset[j];
          if (j >= k && y >= p.lo_m[k] - kEps && y < p.x0_m[k] - kEps) Ls[k].push_back(y);
          if (j <= k && y <= p.hi_m[k] + kEps && y > p.x0_m[k] + kEps) Rs[k].push_back(y);
        }
      unique_sorted(Ls[k]);
      unique_sorted(Rs[k]);
      fits = fits && (Ls[k].size() + 1.0) * (Rs[k].size() + 1.0) <= pairs_per_cafe;
    }
    return fits;
  };
  // the work positions are among the complete candidates: when they alone do not fit, neither do all
  const bool few = candidates(0);
  if (couple && !few) return floor_s;  // the crews' rules need every slot as a candidate
  const bool complete = !couple && few && candidates(n);
  if (!complete && !couple) {
    if (few) candidates(0);
    const std::size_t keep = std::max<std::size_t>(1, static_cast<std::size_t>(std::sqrt(pairs_per_cafe)) - 1);
    auto thin = [keep](std::vector<double>& v) {
      if (v.size() <= keep) return;
      std::vector<double> out;
      for (std::size_t i = 0; i < keep; ++i) out.push_back(v[i * v.size() / keep]);
      v = std::move(out);
    };
    for (int k = 0; k < n; ++k) thin(Ls[k]), thin(Rs[k]);
  }
  for (int k = 0; k < n; ++k) {
    Ls[k].push_back(p.x0_m[k]);
    Rs[k].insert(Rs[k].begin(), p.x0_m[k]);
  }
  // per candidate: the work it must see served below (for L') and the most it may reach (for R')
  std::vector<std::vector<double>> need(n), reach(n);
  for (int k = 0; k < n; ++k) {
    for (std::size_t l = 0; l < Ls[k].size(); ++l)
      need[k].push_back(l == 0 ? served_below(p.lo_m[k]) : served_upto(Ls[k][l - 1]));
    for (std::size_t r = 0; r < Rs[k].size(); ++r)
      reach[k].push_back(r + 1 == Rs[k].size() ? served_upto(p.hi_m[k]) : served_below(Rs[k][r + 1]));
  }
  // for CAFE k's candidates: how many of CAFE k−1's candidates may go with them (complete sets:
  // the ends themselves are exact, L_{k−1} ≤ L_k − g and R_{k−1} ≤ R_k − g)
  std::vector<std::vector<std::size_t>> lcount(n), rcount(n);
  for (int k = 1; k < n; ++k) {
    const double g = p.gap_m[k - 1];
    const std::vector<double>& PL = Ls[k - 1];
    const std::vector<double>& PR = Rs[k - 1];
    for (double L : Ls[k]) {
      if (complete) {
        lcount[k].push_back(std::upper_bound(PL.begin(), PL.end(), L - g + kEps) - PL.begin());
        continue;
      }
      // entries ≤ up(L − g): all up to and including the least one ≥ L − g
      const std::size_t i = std::lower_bound(PL.begin(), PL.end(), L - g - kEps) - PL.begin();
      lcount[k].push_back(std::min(PL.size(), i + 1));
    }
    for (std::size_t r = 0; r < Rs[k].size(); ++r) {
      const double next = complete ? Rs[k][r] : r + 1 == Rs[k].size() ? p.hi_m[k] + kEps : Rs[k][r + 1];
      rcount[k].push_back(std::upper_bound(PR.begin(), PR.end(), next - g + kEps) - PR.begin());
    }
  }
  // The crews' rules (only with `couple`; without, one bin and one class and nothing below applies).
  // bins[k]: the values the open-crew threshold of CAFE k takes (the s2 of the crews its ranges
  // may cover, below the next CAFE's start), ascending, then +inf; a state's value in bin b is the most work served with a
  // threshold ≥ bins[k][b]. starts[k]: the first of Rs[k] at or above each crew's s1 (and 0),
  // ascending: the classes of R_k over which CAFE k + 1's open crews are the same. pair_start[k][c]:
  // crew c's class start in Rs[k]; pair_bin[k][c]: the bin of its s2. between[k][l]: the largest s2 of the crews with s1 below Ls[k][l]
  // (a range ending below it lies strictly between that crew's slots).
  std::vector<std::vector<double>> bins(n), between(n);
  std::vector<std::vector<std::size_t>> starts(n), cls(n), pair_start(n), pred_bin(n), pair_bin(n);
  for (int k = 0; k < n; ++k) {
    // a threshold at or above the next CAFE's start is no threshold (its left end never exceeds
    // its start); the last CAFE may leave none
    for (const Pair& c : pairs)
      if (c.s1 >= Ls[k].front() - kEps && c.s2 <= Rs[k].back() + kEps && k + 1 < n && c.s2 < p.x0_m[k + 1] - kEps)
        bins[k].push_back(c.s2);
    unique_sorted(bins[k]);
    bins[k].push_back(kInf);
    starts[k].push_back(0);
    for (const Pair& c : pairs) {
      const std::size_t s = std::lower_bound(Rs[k].begin(), Rs[k].end(), c.s1 - kEps) - Rs[k].begin();
      pair_start[k].push_back(s);
      if (s < Rs[k].size()) starts[k].push_back(s);
    }
    std::sort(starts[k].begin(), starts[k].end());
    starts[k].erase(std::unique(starts[k].begin(), starts[k].end()), starts[k].end());
    for (std::size_t r = 0, c = 0; r < Rs[k].size(); ++r) {
      while (c + 1 < starts[k].size() && starts[k][c + 1] <= r) ++c;
      cls[k].push_back(c);
    }
    double most = -kInf;
    std::size_t c = 0;
    for (double L : Ls[k]) {
      for (; c < pairs.size() && pairs[c].s1 < L - kEps; ++c) most = std::max(most, pairs[c].s2);
      between[k].push_back(most);
    }
    if (k > 0)
      for (double L : Ls[k])
        pred_bin[k].push_back(std::lower_bound(bins[k - 1].begin(), bins[k - 1].end(), L - kEps) - bins[k - 1].begin());
    for (const Pair& c : pairs)
      pair_bin[k].push_back(std::lower_bound(bins[k].begin(), bins[k].end(), c.s2 - kEps) - bins[k].begin());
  }
  if (couple) {  // the states times the bins within max_pairs too
    double cells = 0;
    for (int k = 0; k < n; ++k) cells += static_cast<double>(Ls[k].size()) * Rs[k].size() * bins[k].size();
    if (cells > max_pairs) return floor_s;
  }
  // cur[(l·|R| + r)·|bins| + b]: the most work CAFEs 0..k serve with CAFE k's ends L[l], R[r] and an
  // open-crew threshold ≥ bins[b] (−1 = none); prev: the same for CAFE k − 1, turned into prefix
  // maxima over l and, within each class, over r (the best predecessor); whole: per l and class
  // the prefix maximum over the whole class
  std::vector<double> cur, prev, whole, suffix;
  std::vector<std::size_t> open, least;  // the crews a state covers, by s1
  enum class Answer { no, yes, stopped };
  auto feasible = [&](double C) {
    for (int k = 0; k < n; ++k) {
      if (stopped()) return Answer::stopped;
      const std::size_t nl = Ls[k].size(), nr = Rs[k].size(), nb = bins[k].size();
      std::size_t pr = 0, pb = 0, pc = 0;
      if (k > 0) {
        const std::size_t pl = Ls[k - 1].size();
        pr = Rs[k - 1].size();
        pb = bins[k - 1].size();
        pc = starts[k - 1].size();
        const std::vector<std::size_t>& pcls = cls[k - 1];
        whole.assign(pl * pc * pb, -1.0);
        for (std::size_t l = 0; l < pl; ++l)
          for (std::size_t r = 0; r < pr; ++r)
            for (std::size_t b = 0; b < pb; ++b) {
              double& v = prev[(l * pr + r) * pb + b];
              if (l > 0) v = std::max(v, prev[((l - 1) * pr + r) * pb + b]);
              if (r > 0 && pcls[r - 1] == pcls[r]) v = std::max(v, prev[(l * pr + r - 1) * pb + b]);
              if (r + 1 == pr || pcls[r + 1] != pcls[r]) whole[(l * pc + pcls[r]) * pb + b] = v;
            }
      }
      cur.assign(nl * nr * nb, -1.0);
      bool any = false;
      for (std::size_t l = 0; l < nl; ++l)
        for (std::size_t r = 0; r < nr; ++r) {
          const double L = Ls[k][l], R = Rs[k][r];
          if (between[k][l] > R + kEps) continue;  // (a): a crew's slots on both sides
          // a CAFE that stays at its start need not be ready: it serves nothing then
          double cap = C - p.ready_s[k] - walk_m(L, R, p.x0_m[k]) / p.speed_mps;
          if (cap < 0 && l + 1 == nl && r == 0) cap = 0;
          if (cap < 0) continue;
          // the crews this range covers, by s1; the least s2 of each suffix of them
          open.clear();
          for (std::size_t c = std::lower_bound(pairs.begin(), pairs.end(), L - kEps,
                                                [](const Pair& a, double x) { return a.s1 < x; }) -
                               pairs.begin();
               c < pairs.size() && pairs[c].s1 <= R + kEps; ++c)
            if (pairs[c].s2 <= R + kEps) open.push_back(c);
          // least[j]: the bin of the least s2 of open[j..] (the last CAFE may leave none open)
          least.assign(open.size() + 1, nb - 1);
          for (std::size_t j = open.size(); j-- > 0;) least[j] = std::min(least[j + 1], pair_bin[k][open[j]]);
          auto take = [&](double before, std::size_t j) {
            if (before < need[k][l] - 1e-9 * std::max(1.0, total) || (k + 1 == n && j < open.size())) return;
            double& v = cur[(l * nr + r) * nb + least[j]];
            v = std::max(v, std::max(before, std::min(before + cap, reach[k][r])));
            any = true;
          };
          if (k == 0) {
            take(0.0, 0);  // no CAFE below: every crew covered stays open
            continue;
          }
          const std::size_t il = lcount[k][l], ir = rcount[k][r];
          if (il == 0 || ir == 0) continue;
          // suffix[c]: the best predecessor with R_{k−1} in class c or above (below ir)
          const std::size_t b = pred_bin[k][l], top = cls[k - 1][ir - 1];
          suffix.assign(top + 1, -1.0);
          suffix[top] = prev[((il - 1) * pr + ir - 1) * pb + b];
          for (std::size_t c = top; c-- > 0;) suffix[c] = std::max(suffix[c + 1], whole[((il - 1) * pc + c) * pb + b]);
          // R_{k−1} below the s1 of open[0], open[1], ...: those crews and the ones above stay open
          // (a later j in the same bin has no better predecessor; after the +inf bin none is better)
          for (std::size_t j = 0; j <= open.size(); ++j) {
            const std::size_t from = j == 0 ? 0 : pair_start[k - 1][open[j - 1]];
            if (from >= ir) break;
            if (j > 0 && least[j] == least[j - 1] && k + 1 < n) continue;
            const double before = suffix[cls[k - 1][from]];
            if (before >= 0) take(before, j);
            if (least[j] == nb - 1 && k + 1 < n) break;
          }
        }
      if (!any) return Answer::no;
      // a threshold ≥ bins[b] holds for every larger bin's states too
      for (std::size_t s = 0; s < nl * nr; ++s)
        for (std::size_t b = nb - 1; b-- > 0;) cur[s * nb + b] = std::max(cur[s * nb + b], cur[s * nb + b + 1]);
      std::swap(cur, prev);
    }
    // the last CAFE leaves no crew open
    const std::size_t nb = bins[n - 1].size();
    for (std::size_t s = nb - 1; s < prev.size(); s += nb)
      if (prev[s] >= total - 1e-9 * std::max(1.0, total)) return Answer::yes;
    return Answer::no;
  };
  double lo = floor_s, hi = total + 1;
  for (int k = 0; k < n; ++k) hi = std::max(hi, p.ready_s[k] + total + 2 * (p.hi_m[k] - p.lo_m[k]) / p.speed_mps + 1);
  // nothing to gain when the relaxation is met at the floor already
  if (hi <= lo || (lo > 0 && feasible(lo) != Answer::no)) return floor_s;
  // upward from the floor in doubling steps (the relaxation is usually close to it), then bisection
  for (double step = 1e-3 * std::max(1.0, lo);; step *= 2) {
    const double t = std::min(hi, lo + step);
    const Answer a = feasible(t);
    if (a == Answer::stopped) return lo;
    if (a == Answer::yes) {
      hi = t;
      break;
    }
    if (t >= hi) return floor_s;  // not met even where every CAFE could walk its whole range
    lo = t;
  }
  for (int it = 0; it < 60 && hi - lo > 1e-9 * std::max(1.0, hi); ++it) {
    const double mid = 0.5 * (lo + hi);
    const Answer a = feasible(mid);
    if (a == Answer::stopped) break;
    (a == Answer::yes ? hi : lo) = mid;
  }
  return lo;
}

}  // namespace

double assignment_bound(const Problem& p, double max_pairs, double floor_s, const BoundStop& stop) {
  const int m = p.n_jobs;
  if (p.n_cafes < 2 || m == 0) return floor_s;
  Stopper stopped(stop);
  double sweep = sweep_bound(p, max_pairs, floor_s, stopped, false);
  sweep = sweep_bound(p, max_pairs, sweep, stopped, true);
  for (const Job& job : p.jobs)
    if (!solo_visit(job)) return sweep;
  if (p.n_cafes > 2) return sweep;
  const std::vector<double> proc = processing(p);
  const double g = p.gap_m[0], v = p.speed_mps;
  // eligibility and candidate hull ends per CAFE (its tasks' positions and its start)
  std::vector<std::array<bool, 2>> eligible(m, {false, false});
  std::array<std::vector<double>, 2> cand;
  for (int j = 0; j < m; ++j)
    for (int b : p.jobs[j].blocks) {
      eligible[j][b] = true;
      cand[b].push_back(p.jobs[j].slot_m[0]);
    }
  for (int k = 0; k < 2; ++k) {
    cand[k].push_back(p.x0_m[k]);
    std::sort(cand[k].begin(), cand[k].end());
    cand[k].erase(std::unique(cand[k].begin(), cand[k].end(), [](double x, double y) { return std::abs(x - y) <= kEps; }),
                  cand[k].end());
  }
  // dwells on a grid, rounded down (a relaxation): unit 1 when they are small integers
  double total = 0;
  bool integral = true;
  for (double t : proc) {
    total += t;
    integral = integral && std::abs(t - std::round(t)) <= 1e-9;
  }
  const double unit = integral && total <= 65536 ? 1.0 : std::max(total, 1e-9) / 16384;
  std::vector<int> units(m);
  for (int j = 0; j < m; ++j) units[j] = static_cast<int>(std::floor(proc[j] / unit + 1e-9));
  const int max_units = std::accumulate(units.begin(), units.end(), 0);
  const std::size_t words = static_cast<std::size_t>(max_units) / 64 + 1;
  struct Hull {
    double lo, hi;
  };
  auto hulls = [&](int k) {
    std::vector<Hull> out;
    for (double lo : cand[k])
      for (double hi : cand[k])
        if (lo <= p.x0_m[k] + kEps && hi >= p.x0_m[k] - kEps && lo <= hi + kEps) out.push_back({lo, hi});
    return out;
  };
  const std::vector<Hull> H0 = hulls(0), H1 = hulls(1);
  const double work = static_cast<double>(H0.size()) * H1.size() * (m + words * m);
  if (work > 2e8) return sweep;
  std::vector<std::uint64_t> bits(words);
  double best = kInf;
  for (const Hull& h0 : H0)
    for (const Hull& h1 : H1) {
      if (stopped()) return sweep;  // the least over every pair of hulls, or nothing
      // the position ranges: CAFE 0 is pushed left of CAFE 1's leftmost task, CAFE 1 right of CAFE 0's rightmost
      const double lo0 = std::min(h0.lo, h1.lo - g), hi1 = std::max(h1.hi, h0.hi + g);
      if (lo0 < p.lo_m[0] - kEps || hi1 > p.hi_m[1] + kEps) continue;
      // walk and work; a CAFE with neither need not be ready
      double base0 = walk_m(lo0, h0.hi, p.x0_m[0]) / v;
      double base1 = walk_m(h1.lo, hi1, p.x0_m[1]) / v;
      auto finish = [&](int k, double busy) { return busy > 0 ? p.ready_s[k] + busy : 0.0; };
      if (std::max(finish(0, base0), finish(1, base1)) >= best) continue;
      std::fill(bits.begin(), bits.end(), 0);
      bits[0] = 1;
      int either = 0;
      bool ok = true;
      for (int j = 0; j < m && ok; ++j) {
        const double x = p.jobs[j].slot_m[0];
        const bool in0 = eligible[j][0] && x >= h0.lo - kEps && x <= h0.hi + kEps;
        const bool in1 = eligible[j][1] && x >= h1.lo - kEps && x <= h1.hi + kEps;
        if (in0 && in1) {
          // bits |= bits << units[j]
          const int s = units[j], ws = s / 64, bs = s % 64;
          for (std::size_t w = words; w-- > 0;) {
            std::uint64_t add = 0;
            if (w >= static_cast<std::size_t>(ws)) {
              add = bits[w - ws] << bs;
              if (bs && w >= static_cast<std::size_t>(ws) + 1) add |= bits[w - ws - 1] >> (64 - bs);
            }
            bits[w] |= add;
          }
          either += s;
        } else if (in0) {
          base0 += proc[j];
        } else if (in1) {
          base1 += proc[j];
        } else {
          ok = false;
        }
      }
      if (!ok) continue;
      for (int s = 0; s <= either; ++s)
        if (bits[s / 64] >> (s % 64) & 1u)
          best = std::min(best, std::max(finish(0, base0 + s * unit), finish(1, base1 + (either - s) * unit)));
    }
  return std::isfinite(best) ? std::max(best, sweep) : sweep;
}

BoundParts strong_bounds(const Problem& p, const Bounds& base, const BoundStop& stop) {
  BoundParts b;
  b.base_s = base.lower_bound_s;
  b.workload_s = std::max(b.base_s, workload_bound(p));
  b.drive_s = std::max(b.workload_s, drive_bound(p));
  b.interference_s = interference_bound(p, base, b.drive_s, stop);
  b.split_s = window_split_bound(p, base, b.interference_s, stop);
  b.sequence_s = sequence_bound(p, base, b.split_s, stop);
  b.assignment_s = assignment_bound(p, 4.0e6, b.sequence_s, stop);
  b.lower_bound_s = b.assignment_s;
  // every optimum lies on the grid (engine/exact.hpp): the next grid point is a bound too
  if (const double u = optimum_grid_s(p); u > 0) b.lower_bound_s = std::ceil(b.lower_bound_s / u - 1e-9) * u;
  return b;
}

}  // namespace cafes::engine
