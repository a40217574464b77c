#include "cafes/planner/motion/engine/problem.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <sstream>

namespace cafes::engine {

namespace {
constexpr double kEps = 1e-9;

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}
}  // namespace

double Problem::processing_s(const Job& job) const {
  return job.duration_s + job.place_duration_s + (job.move_m > 0 ? travel_s(job.move_m) : 0.0);
}

double Problem::travel_s(double dist_m) const {
  if (dist_m <= kEps) return 0.0;
  const double t = dist_m / speed_mps;
  if (t + kEps >= switch_time_s) return t;
  return t + 3.0 * switch_time_s;  // overshoot and back: legs of at least switch_time, a stop between
}

bool Problem::qcsp_like() const {
  if (switch_time_s > 0 || max_clamped > 0 || stagger_s > 0) return false;
  for (const Job& j : jobs)
    if (j.kind != TaskKind::visit || j.crew != 1) return false;
  return true;
}

CompileResult compile(const Scenario& sc, double stagger_s) {
  CompileResult out;
  Problem& p = out.problem;
  auto fail = [&](std::string why) {
    out.infeasible = true;
    out.reason = std::move(why);
    return out;
  };
  const Rig& rig = sc.rig;
  p.n_cafes = static_cast<int>(sc.cafes.size());
  p.n_jobs = static_cast<int>(sc.tasks.size());
  p.speed_mps = rig.drive.speed_mps;
  p.switch_time_s = rig.clamp.switch_time_s;
  p.engage_delay_s = rig.clamp.engage_delay_s;
  p.max_clamped = rig.drive.max_clamped ? *rig.drive.max_clamped : 0;
  p.stagger_s = std::max(0.0, stagger_s);
  const int n = p.n_cafes;
  if (n == 0) {
    if (p.n_jobs > 0) return fail("task '" + sc.tasks[0].id + "': the scenario has no CAFE to do it");
    return out;
  }
  if (p.max_clamped > 0 && p.max_clamped < 1) return fail("drive.max_clamped below 1: no CAFE can ever move");
  p.x0_m.resize(n);
  p.ready_s.resize(n);
  p.lo_m.resize(n);
  p.hi_m.resize(n);
  p.gap_m.assign(std::max(0, n - 1), 0.0);
  for (int c = 0; c < n; ++c) {
    const CafeSpec& cs = sc.cafes[c];
    p.x0_m[c] = cs.position_m;
    p.ready_s[c] = std::max(0.0, cs.ready_s);
    double lo = rig.travel_min_m, hi = rig.travel_max_m;
    if (cs.has_zone) {
      lo = std::max(lo, cs.zone_min_m);
      hi = std::min(hi, cs.zone_max_m);
    }
    p.lo_m[c] = lo;
    p.hi_m[c] = hi;
    if (c + 1 < n) p.gap_m[c] = 0.5 * (cs.length_m + sc.cafes[c + 1].length_m) + rig.min_gap_m;
  }
  for (int c = 1; c < n; ++c) p.lo_m[c] = std::max(p.lo_m[c], p.lo_m[c - 1] + p.gap_m[c - 1]);
  for (int c = n - 2; c >= 0; --c) p.hi_m[c] = std::min(p.hi_m[c], p.hi_m[c + 1] - p.gap_m[c]);
  for (int c = 0; c < n; ++c) {
    if (p.lo_m[c] > p.hi_m[c] + kEps)
      return fail("CAFE '" + sc.cafes[c].id + "': no room on the line for it beside its neighbours (zones, travel range, gaps)");
    if (p.x0_m[c] < p.lo_m[c] - kEps || p.x0_m[c] > p.hi_m[c] + kEps)
      return fail("CAFE '" + sc.cafes[c].id + "': start position " + fmt(p.x0_m[c]) +
                  " m is outside where it can stand [" + fmt(p.lo_m[c]) + ", " + fmt(p.hi_m[c]) + "] m");
    if (c + 1 < n && p.x0_m[c + 1] - p.x0_m[c] < p.gap_m[c] - kEps)
      return fail("CAFEs '" + sc.cafes[c].id + "' and '" + sc.cafes[c + 1].id + "' start closer than their gap " +
                  fmt(p.gap_m[c]) + " m");
  }

  p.jobs.resize(p.n_jobs);
  for (int j = 0; j < p.n_jobs; ++j) {
    const TaskSpec& t = sc.tasks[j];
    Job& job = p.jobs[j];
    job.kind = t.kind;
    job.crew = t.kind == TaskKind::mirror ? 2 : std::max(1, t.crew);
    if (!t.cafes.empty()) job.crew = static_cast<int>(t.cafes.size());
    const int k = job.crew;
    job.release_s = std::max(0.0, t.release_s);
    if (t.due_s) job.due_s = *t.due_s;
    job.preds = t.after;
    if (k > n)
      return fail("task '" + t.id + "': needs a crew of " + std::to_string(k) + " CAFEs but the scenario has only " +
                  std::to_string(n));
    job.slot_m.resize(k);
    job.slot_to_m.resize(k);
    switch (t.kind) {
      case TaskKind::visit:
        job.duration_s = t.duration_s;
        for (int i = 0; i < k; ++i) job.slot_m[i] = job.slot_to_m[i] = t.position_m + (i - (k - 1) / 2.0) * t.separation_m;
        break;
      case TaskKind::carry:
        job.duration_s = t.duration_s;
        job.place_duration_s = t.place_duration_s;
        job.move_m = std::abs(t.to_m - t.position_m);
        for (int i = 0; i < k; ++i) {
          job.slot_m[i] = t.position_m + (i - (k - 1) / 2.0) * t.separation_m;
          job.slot_to_m[i] = t.to_m + (i - (k - 1) / 2.0) * t.separation_m;
        }
        break;
      case TaskKind::mirror:
        job.duration_s = 0;
        job.slot_m = {t.position_m - t.from_separation_m / 2, t.position_m + t.from_separation_m / 2};
        job.slot_to_m = {t.position_m - t.to_separation_m / 2, t.position_m + t.to_separation_m / 2};
        job.move_m = std::abs(t.to_separation_m - t.from_separation_m) / 2;
        break;
    }
    if ((t.kind == TaskKind::carry || t.kind == TaskKind::mirror) && job.move_m > kEps &&
        job.move_m / p.speed_mps + kEps < p.switch_time_s)
      return fail("task '" + t.id + "': its move of " + fmt(job.move_m) + " m is shorter than one clamp switch allows (" +
                  fmt(p.speed_mps * p.switch_time_s) + " m at the strand speed)");
    if ((t.kind == TaskKind::carry || t.kind == TaskKind::mirror) && job.move_m > kEps && p.max_clamped > 0 &&
        k > p.max_clamped)
      return fail("task '" + t.id + "': its " + std::to_string(k) + " CAFEs must ride the moving strands together but "
                  "drive.max_clamped is " + std::to_string(p.max_clamped));
    // eligible blocks
    std::string why;
    auto fits = [&](int b) {
      for (int i = 0; i < k; ++i) {
        const int c = b + i;
        for (double x : {job.slot_m[i], job.slot_to_m[i]})
          if (x < p.lo_m[c] - kEps || x > p.hi_m[c] + kEps) {
            why = "position " + fmt(x) + " m is outside every eligible CAFE's reach (zones, travel range)";
            return false;
          }
        if (i + 1 < k) {
          const double sep = std::min(job.slot_m[i + 1] - job.slot_m[i], job.slot_to_m[i + 1] - job.slot_to_m[i]);
          if (sep < p.gap_m[c] - kEps) {
            why = "separation " + fmt(sep) + " m is below the CAFEs' minimum centre distance " + fmt(p.gap_m[c]) + " m";
            return false;
          }
        }
      }
      return true;
    };
    if (!t.cafes.empty()) {
      const int b = t.cafes[0];
      for (int i = 0; i < k; ++i)
        if (t.cafes[i] != b + i)
          return fail("task '" + t.id + "': its CAFEs are not neighbours on the line");
      if (b < 0 || b + k > n) return fail("task '" + t.id + "': unknown CAFE");
      if (fits(b)) job.blocks.push_back(b);
    } else {
      for (int b = 0; b + k <= n; ++b)
        if (fits(b)) job.blocks.push_back(b);
    }
    if (job.blocks.empty()) return fail("task '" + t.id + "': " + (why.empty() ? "no eligible CAFE" : why));
  }
  for (int j = 0; j < p.n_jobs; ++j)
    for (int q : p.jobs[j].preds) {
      if (q < 0 || q >= p.n_jobs) return fail("task '" + sc.tasks[j].id + "': unknown task in after");
      p.jobs[q].succs.push_back(j);
    }
  // topological order (Kahn, smallest index first: deterministic)
  std::vector<int> indeg(p.n_jobs);
  for (int j = 0; j < p.n_jobs; ++j) indeg[j] = static_cast<int>(p.jobs[j].preds.size());
  std::priority_queue<int, std::vector<int>, std::greater<int>> ready;
  for (int j = 0; j < p.n_jobs; ++j)
    if (indeg[j] == 0) ready.push(j);
  while (!ready.empty()) {
    const int j = ready.top();
    ready.pop();
    p.topo.push_back(j);
    for (int s : p.jobs[j].succs)
      if (--indeg[s] == 0) ready.push(s);
  }
  if (static_cast<int>(p.topo.size()) != p.n_jobs) {
    for (int j = 0; j < p.n_jobs; ++j)
      if (indeg[j] > 0) return fail("task '" + sc.tasks[j].id + "': cyclic precedence (after)");
  }
  return out;
}

double shared_finish_s(std::vector<double>& free_s, double work_s) {
  std::sort(free_s.begin(), free_s.end());
  double best = 1e300, sum = work_s;
  for (std::size_t s = 0; s < free_s.size(); ++s) {
    sum += free_s[s];
    best = std::min(best, sum / static_cast<double>(s + 1));
  }
  return best;
}

Bounds lower_bounds(const Problem& p) {
  Bounds b;
  const int m = p.n_jobs;
  b.head_s.assign(m, 0.0);
  b.tail_s.assign(m, 0.0);
  if (m == 0) return b;
  std::vector<double> proc(m), reach(m);
  for (int j = 0; j < m; ++j) {
    const Job& job = p.jobs[j];
    proc[j] = p.processing_s(job);
    double best = 1e300;
    for (int blk : job.blocks) {
      double arrive = 0;
      for (int i = 0; i < job.crew; ++i) {
        const int c = blk + i;
        const double d = std::abs(p.x0_m[c] - job.slot_m[i]);
        const double a = p.ready_s[c] + (d > kEps ? p.engage_delay_s + p.travel_s(d) : 0.0);
        arrive = std::max(arrive, a);
      }
      best = std::min(best, arrive);
    }
    reach[j] = best;
  }
  // a predecessor that only the same single CAFE can do: that CAFE also travels between them
  auto same_cafe = [&](int q, int j) {
    const Job& a = p.jobs[q];
    const Job& c = p.jobs[j];
    return a.crew == 1 && c.crew == 1 && a.blocks.size() == 1 && c.blocks == a.blocks;
  };
  auto link = [&](int q, int j) {
    return same_cafe(q, j) ? p.travel_s(std::abs(p.jobs[j].slot_m[0] - p.jobs[q].slot_to_m[0])) : 0.0;
  };
  for (int j : p.topo) {
    double h = std::max(p.jobs[j].release_s, reach[j]);
    for (int q : p.jobs[j].preds) h = std::max(h, b.head_s[q] + proc[q] + link(q, j));
    b.head_s[j] = h;
  }
  for (auto it = p.topo.rbegin(); it != p.topo.rend(); ++it) {
    const int j = *it;
    double t = 0;
    for (int s : p.jobs[j].succs) t = std::max(t, link(j, s) + proc[s] + b.tail_s[s]);
    b.tail_s[j] = t;
  }
  double lb = 0;
  for (int j = 0; j < m; ++j) {
    lb = std::max(lb, b.head_s[j] + proc[j] + b.tail_s[j]);
    if (b.violated_due < 0 && b.head_s[j] + proc[j] > p.jobs[j].due_s + 1e-9 * std::max(1.0, p.jobs[j].due_s))
      b.violated_due = j;
  }
  // workload over every interval of CAFEs [a, c]: the member-time of tasks that must
  // (partly) be done by these CAFEs, shared by those that work, from their ready times.
  const int n = p.n_cafes;
  // The least number of members a job gives [a, c] over its blocks: the overlap of a
  // block with the interval is unimodal in the block, so the least is at its first or
  // last block. Crew-1 jobs count in full when both lie in [a, c]: W[a][c] is a 2-D
  // dominance sum of T[first][last], cumulated over first downwards and last upwards.
  std::vector<std::vector<double>> W(n, std::vector<double>(n, 0.0));
  std::vector<double> extra(static_cast<std::size_t>(n) * n, 0.0);  // the crews' share, not cumulated
  for (int j = 0; j < m; ++j) {
    const Job& job = p.jobs[j];
    const int first = job.blocks.front(), last = job.blocks.back(), k = job.crew;
    if (k == 1) {
      W[first][last] += proc[j];
      continue;
    }
    auto ov = [&](int blk, int a, int c) { return std::max(0, std::min(c, blk + k - 1) - std::max(a, blk) + 1); };
    for (int a = 0; a <= std::min(n - 1, first + k - 1); ++a)
      for (int c = std::max(a, last); c < n; ++c) extra[a * n + c] += std::min(ov(first, a, c), ov(last, a, c)) * proc[j];
  }
  for (int a = n - 1; a >= 0; --a)
    for (int c = 0; c < n; ++c) {
      if (a + 1 < n) W[a][c] += W[a + 1][c];
      if (c > 0) W[a][c] += W[a][c - 1];
      if (a + 1 < n && c > 0) W[a][c] -= W[a + 1][c - 1];
    }
  std::vector<double> ready;
  for (int a = 0; a < n; ++a)
    for (int c = a; c < n; ++c) {
      const double work = W[a][c] + extra[a * n + c];
      if (work <= 0) continue;
      ready.assign(p.ready_s.begin() + a, p.ready_s.begin() + c + 1);
      lb = std::max(lb, shared_finish_s(ready, work));
    }
  // tasks closer together than any two CAFEs can stand cannot overlap in time
  double gmin = 1e300;
  for (double g : p.gap_m) gmin = std::min(gmin, g);
  if (n >= 1 && gmin > kEps) {
    std::vector<int> solo;
    for (int j = 0; j < m; ++j)
      if (p.jobs[j].kind == TaskKind::visit && p.jobs[j].crew == 1) solo.push_back(j);
    std::sort(solo.begin(), solo.end(), [&](int x, int y) {
      return p.jobs[x].slot_m[0] != p.jobs[y].slot_m[0] ? p.jobs[x].slot_m[0] < p.jobs[y].slot_m[0] : x < y;
    });
    std::size_t lo = 0;
    for (std::size_t hi = 0; hi < solo.size(); ++hi) {
      while (p.jobs[solo[hi]].slot_m[0] - p.jobs[solo[lo]].slot_m[0] >= gmin - kEps) ++lo;
      double sum = 0, h = 1e300, t = 1e300;
      for (std::size_t k = lo; k <= hi; ++k) {
        sum += proc[solo[k]];
        h = std::min(h, b.head_s[solo[k]]);
        t = std::min(t, b.tail_s[solo[k]]);
      }
      lb = std::max(lb, h + sum + t);
    }
  }
  b.lower_bound_s = lb;
  return b;
}

}  // namespace cafes::engine
