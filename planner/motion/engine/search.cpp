#include "cafes/planner/motion/engine/search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <functional>

#include "cafes/planner/motion/engine/exact.hpp"
#include "cafes/planner/motion/engine/two_pass.hpp"
#include "cafes/planner/motion/engine/uds.hpp"

namespace cafes::engine {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// The unidirectional search's value of an assignment without a unidirectional schedule (its
/// arcs make a cycle): kNoSchedule × (1 + the jobs the cycles leave unscheduled), above every
/// makespan, so that the search is drawn towards fewer; a move refused without an evaluation (it
/// closes a cycle against a schedule) is worth kRefused.
constexpr double kNoSchedule = 1e12;
constexpr double kRefused = 2 * kNoSchedule;
/// The most tasks for which the best's order is made canonical after the budget (a few
/// evaluations: at 4,000 tasks about 2 ms each).
constexpr int kCanonicalJobs = 5000;
/// The most rounds of it (each one evaluation).
constexpr int kCanonicalRounds = 4;
using Clock = std::chrono::steady_clock;

/// splitmix64: small, fast, identical on every platform (std distributions are not).
struct Rng {
  std::uint64_t s;
  /// The state is the seed through the splitmix64 finaliser (twice), so neighbouring
  /// seeds start at unrelated points of the sequence: independent streams.
  explicit Rng(std::uint64_t seed) : s(mix(mix(seed ^ 0x6A09E667F3BCC908ull))) {}
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  int below(int n) { return n <= 1 ? 0 : static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
};

double centre(const Job& j) {
  double s = 0;
  for (double x : j.slot_m) s += x;
  return s / static_cast<double>(j.slot_m.size());
}

bool lex_less(double a1, double a2, double b1, double b2) {
  const double e1 = 1e-9 * std::max(1.0, std::abs(b1));
  if (a1 < b1 - e1) return true;
  if (a1 > b1 + e1) return false;
  return a2 < b2 - 1e-9 * std::max(1.0, std::abs(b2));
}

/// One run's share of the budget: it ends after `iters` steps or once the budget's
/// fraction has advanced by `span`, whichever comes first (so a run fits a short time
/// limit and still restarts when the time is long); progress() runs from 0 to 1.
struct Run {
  const Budget& budget;
  double f0, span;
  long long iters;
  double progress(long long it) const {
    const double by_budget = span > 0 ? (budget.fraction() - f0) / span : 1.0;
    return std::max(static_cast<double>(it) / static_cast<double>(std::max(1LL, iters)), by_budget);
  }
  bool done(long long it) const { return progress(it) >= 1.0; }
};

}  // namespace
namespace {

class Searcher {
 public:
  Searcher(const Problem& p, double lb, const SearchOptions& o, Budget& budget)
      : p_(p), lb_(lb), opt_(o), budget_(budget), sgs_(p), rng_(o.seed), sgs_work_(evaluation_work(p)) {}

  SearchResult run();

 private:
  const Problem& p_;
  double lb_;
  SearchOptions opt_;
  Budget& budget_;
  Sgs sgs_;
  Rng rng_;
  double sgs_work_;
  SearchResult best_;
  long long evals_ = 0;
  double longest_eval_s_ = 0;

  bool optimal() const { return best_.found && best_.timetable.makespan_s <= lb_ * (1 + 1e-9) + 1e-12 &&
                                best_.timetable.tardiness_s <= 0; }
  /// True when the search must stop: the budget says so or the bound proves the best.
  bool out_of_time() {
    if (optimal()) return budget_.stop(StopReason::optimal);
    return budget_.poll();
  }
  /// Still in the phase that ends at `end` of the budget (and not stopped).
  bool in_phase(double end) { return !out_of_time() && budget_.fraction() < end; }
  /// `whole`: never cut short (otherwise, once a schedule exists, the budget may cut it short).
  Timetable eval(const Solution& s, bool jit, bool whole = false) {
    ++evals_;
    budget_.count(sgs_work_);
    sgs_.abort_on(best_.found && !whole ? &budget_ : nullptr);
    const auto t0 = Clock::now();
    Timetable tt = sgs_.run(s, jit, false);
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    if (dt > longest_eval_s_) {
      longest_eval_s_ = dt;
      budget_.reserve(std::min(0.5 * budget_.time_limit_s(), 1.2 * dt));  // time to record the best at the end
    }
    return tt;
  }
  /// dispatch_order, cut short (empty) by the budget once a schedule exists.
  std::vector<int> dispatch(const std::vector<int>& block) {
    if (!best_.found) return dispatch_order(p_, block);
    return dispatch_order(p_, block, [this] { return out_of_time(); });
  }
  void offer(const Solution& s, bool jit, const Timetable& tt) {
    if (!tt.ok) return;
    if (best_.found && !better(tt, best_.timetable)) return;
    const bool improved_mk = !best_.found || tt.makespan_s < best_.timetable.makespan_s - 1e-12 ||
                             tt.tardiness_s < best_.timetable.tardiness_s - 1e-12;
    best_.found = true;
    best_.solution = s;
    best_.jit = jit;
    best_.timetable = tt;
    if (improved_mk && opt_.on_improve && tt.tardiness_s <= 0) opt_.on_improve(tt.makespan_s);
  }

  void uds_search(double phase_end);
  template <class Key>
  std::vector<int> contiguous_start(bool up, Key& key, const std::vector<int>& fallback, double span, bool shake = false);
  void lns();
  /// The best's priority list made its timetable's start order (ties: as it was) while that is
  /// not worse, a few rounds: then the schedule is what its own start times give back (a warm
  /// start from it, WarmStart::start_s, reproduces it). Only up to kCanonicalJobs tasks and, with a
  /// time limit, when its rounds take at most 2 % of it: they come after the budget.
  void canonical_order();
  /// Per CAFE: when its last task in `tt` (of `s`) ends, s.
  std::vector<double> finish_times(const Solution& s, const Timetable& tt) const {
    std::vector<double> fin(p_.n_cafes, 0.0);
    for (int j = 0; j < p_.n_jobs; ++j)
      for (int i = 0; i < p_.jobs[j].crew; ++i) fin[s.block[j] + i] = std::max(fin[s.block[j] + i], tt.jobs[j].end_s);
    return fin;
  }
  void rebalance(long long rounds, double phase_end);
  /// Of the single-CAFE tasks on CAFE `from` (under `block`) that its neighbour `to` may do, the
  /// one nearest `to` on the line (ties: the first by index); −1 when there is none.
  int boundary_task(const std::vector<int>& block, int from, int to) const {
    int pick = -1;
    for (int j = 0; j < p_.n_jobs; ++j) {
      if (p_.jobs[j].crew != 1 || block[j] != from || !p_.jobs[j].allows(to)) continue;
      const double x = p_.jobs[j].slot_m[0];
      if (pick < 0 || (to > from ? x > p_.jobs[pick].slot_m[0] : x < p_.jobs[pick].slot_m[0])) pick = j;
    }
    return pick;
  }
  /// About how many evaluations the whole budget allows (its work limit, else its time limit at
  /// kWorkPerSecond): a property of the problem and the options, not of the machine.
  double evaluations_in_budget() const {
    const double work = budget_.deterministic() ? budget_.work_limit() : budget_.time_limit_s() * kWorkPerSecond;
    return work / sgs_work_;
  }
  void diffuse(double phase_end, bool until_stall);
  /// True when it went through the whole tree (no alternative left in its space).
  bool branch_and_bound(long long nodes, double phase_end);
  /// The exact mode (engine/exact.*) until the phase ends: proves the best optimal (raising the
  /// bound to it), or finds better schedules and realises them.
  void exact(double phase_end);
  bool mutate(Solution& s);
  /// Or-opt on a CAFE's route: where the job at order[i], taken out, goes in the order so as to
  /// come right after the task of one of its CAFEs (a member at random) just below it on the line
  /// or right before the one just above (either at random), that CAFE's tasks being every task
  /// whose block includes it (crews too); i when that CAFE has no other. O(jobs).
  int route_place(const Solution& s, int i);
};

/// Contiguous assignments: the tasks sorted by position (within a position by
/// precedence rank, ordered so that a split position is done first by the CAFE
/// ahead in the sweep), cut into n runs, CAFE c taking run c. Searched by moving the
/// cut points (descent over ±1..±4 moves, then kicks), exhaustively when small.
/// `shake`: the equal-workload cut points are first moved by up to m / 2n tasks at random.
template <class Key>
std::vector<int> Searcher::contiguous_start(bool up, Key& key, const std::vector<int>& fallback, double span, bool shake) {
  const int m = p_.n_jobs, n = p_.n_cafes;
  std::vector<int> rank(m);
  for (int i = 0; i < m; ++i) rank[p_.topo[i]] = i;
  std::vector<int> lst(m);
  std::iota(lst.begin(), lst.end(), 0);
  std::sort(lst.begin(), lst.end(), [&](int a, int b) {
    const double xa = p_.jobs[a].slot_m[0], xb = p_.jobs[b].slot_m[0];
    if (xa != xb) return xa < xb;
    return up ? rank[a] > rank[b] : rank[a] < rank[b];
  });
  std::vector<int> cut(n + 1, 0);  // CAFE c takes lst[cut[c] .. cut[c+1])
  cut[n] = m;
  double total = 0;
  for (int j = 0; j < m; ++j) total += p_.jobs[j].duration_s;
  {
    double cum = 0;
    int c = 1;
    for (int r = 0; r < m && c < n; ++r) {
      cum += p_.jobs[lst[r]].duration_s;
      while (c < n && cum >= total * c / n) cut[c++] = r + 1;
    }
    while (c < n) cut[c++] = m;
  }
  if (shake) {
    const int w = std::max(1, m / (2 * n));
    for (int c = 1; c < n; ++c) cut[c] = std::clamp(cut[c] + rng_.below(2 * w + 1) - w, 0, m);
    std::sort(cut.begin() + 1, cut.end() - 1);
  }
  std::vector<int> a(m);
  auto assign = [&](const std::vector<int>& ct) {
    for (int c = 0; c < n; ++c)
      for (int r = ct[c]; r < ct[c + 1]; ++r) a[lst[r]] = c;
    return a;
  };
  auto score = [&](const std::vector<int>& ct, double* se) {
    assign(ct);
    for (int j = 0; j < m; ++j)
      if (!p_.jobs[j].allows(a[j])) {
        *se = 0;
        return 1e13;
      }
    return key(a, se);
  };
  double bse = 0, bmk = score(cut, &bse);
  std::vector<int> best = cut;
  // exhaustive for few combinations
  double combos = 1;
  for (int k = 1; k < n; ++k) combos = combos * (m + k) / k;
  if (n == 1) return assign(cut);
  if (combos <= 3000) {
    std::vector<int> ct(n + 1, 0);
    ct[n] = m;
    std::function<void(int)> rec = [&](int c) {
      if (budget_.stopped()) return;
      if (c == n) {
        double se;
        const double mk = score(ct, &se);
        if (lex_less(mk, se, bmk, bse)) bmk = mk, bse = se, best = ct;
        out_of_time();
        return;
      }
      for (int r = ct[c - 1]; r <= m; ++r) {
        ct[c] = r;
        rec(c + 1);
      }
    };
    rec(1);
    return assign(best);
  }
  const Run run{budget_, budget_.fraction(), span,
                static_cast<long long>(std::clamp(2.0e7 / (static_cast<double>(m) * m + 1), 300.0, 20000.0))};
  std::vector<int> cur = best;
  double cmk = bmk, cse = bse;
  long long it = 0;
  while (!run.done(it) && !out_of_time()) {
    // descent
    bool improved = true;
    while (improved && !run.done(it)) {
      improved = false;
      for (int c = 1; c < n && !improved; ++c)
        for (int d : {1, -1, 2, -2, 3, -3, 4, -4}) {
          std::vector<int> ct = cur;
          ct[c] += d;
          if (ct[c] < ct[c - 1] || ct[c] > ct[c + 1]) continue;
          double se;
          const double mk = score(ct, &se);
          ++it;
          if (lex_less(mk, se, cmk, cse)) {
            cur = ct, cmk = mk, cse = se;
            improved = true;
            break;
          }
        }
    }
    if (lex_less(cmk, cse, bmk, bse)) best = cur, bmk = cmk, bse = cse;
    // kick
    cur = best;
    for (int k = 0, kicks = 1 + rng_.below(3); k < kicks; ++k) {
      const int c = 1 + rng_.below(n - 1);
      cur[c] = std::clamp(cur[c] + rng_.below(11) - 5, cur[c - 1], cur[c + 1]);
    }
    cmk = score(cur, &cse);
    ++it;
  }
  if (bmk >= kNoSchedule) return fallback;
  return assign(best);
}

void Searcher::uds_search(double phase_end) {
  Uds uds(p_);
  TwoPass tp(p_);
  const int m = p_.n_jobs, n = p_.n_cafes;
  std::vector<char> pass(m, 0), dir_pass[2];
  const double uds_work = 0.2 * m;  // an evaluation costs about as much as 0.2·m job steps of the timetable evaluator
  // one annealing run: about 4e7 pair checks
  const long long iters = static_cast<long long>(std::clamp(4.0e8 / (static_cast<double>(m) * m + 1), 12500.0, 250000.0));
  // runs: upward, downward, then annealing runs with the directions taking turns (a direction
  // without a unidirectional schedule drops out) until the phase ends. Runs from the same best
  // stay in its basin, so of every three pairs of runs two start afresh from a contiguous start
  // with shaken cut points and one from its direction's best.
  std::vector<int> dir_best[2];
  double dir_mk[2] = {kInf, kInf};
  for (int d = 0; in_phase(phase_end) || d < 2; ++d) {
    if (out_of_time()) break;
    // this run's share of what is left of the phase: a quarter, a third, then halves
    const double share = std::max(0.0, phase_end - budget_.fraction()) / (d == 0 ? 4 : d == 1 ? 3 : 2);
    // after the first two runs: a direction has a schedule when its runs found one
    const bool has_up = !dir_best[1].empty(), has_down = !dir_best[0].empty();
    if (d >= 2 && !has_up && !has_down) break;
    const bool up = d < 2 ? d == 0 : !has_down || (has_up && d % 2 == 0);
    // two-pass runs (from the direction's best) after the first in each direction
    const bool two = opt_.two_pass && d >= 2;
    const bool fresh = !two && (d < 2 || (d / 2) % 3 != 0);
    std::vector<int> cur = fresh ? initial_solution(p_, up).block : dir_best[up];
    pass = two ? dir_pass[up] : std::vector<char>(m, 0);
    double cse = 0;
    auto key = [&](const std::vector<int>& a, double* se) {
      double mk = two ? tp.evaluate(a, pass, up, nullptr, se) : uds.evaluate(a, up, nullptr, se);
      ++evals_;
      budget_.count(two ? 2 * uds_work : uds_work);  // a two-pass evaluation: 1.4-2 times the time
      if (!std::isfinite(mk)) {
        mk = kNoSchedule * (1 + (two ? tp.unscheduled() : uds.unscheduled()));
        *se = 0;
      }
      return mk;
    };
    if (fresh) cur = contiguous_start(up, key, cur, 0.2 * share, d >= 2);
    const Run run{budget_, budget_.fraction(), share, iters};
    double cmk = key(cur, &cse);
    std::vector<int> best = cur;
    double bmk = cmk, bse = cse;
    long long since = 0;
    std::vector<char> best_pass = pass;
    std::vector<std::pair<int, int>> undo;  // (job, its CAFE + n · its pass) before the move
    const double t_hi = std::max(1e-6, 0.003 * (bmk < kNoSchedule ? bmk : lb_)), t_lo = t_hi * 0.01;
    constexpr double kAnneal = 0.6;  // the first 60 % of the run anneals, the rest descends
    bool annealing = true;
    auto can = [&](int j, int c) { return c >= 0 && c < n && p_.jobs[j].allows(c); };
    for (long long it = 0; !run.done(it) && !out_of_time(); ++it) {
      budget_.spend(1.0);  // every attempt costs something, refused moves included
      const double prog = run.progress(it);
      undo.clear();
      const double r = rng_.uniform();
      auto save = [&](int j) { undo.push_back({j, cur[j] + n * pass[j]}); };
      auto restore = [&] {
        for (auto it2 = undo.rbegin(); it2 != undo.rend(); ++it2) {
          cur[it2->first] = it2->second % n;
          pass[it2->first] = static_cast<char>(it2->second / n);
        }
      };
      if (two && r < 0.3) {
        // two-pass moves: task j to the other pass (kind 0); all of j's CAFE's tasks to the pass
        // j is not in (1); that CAFE turns at j: its first-pass tasks behind j along the first
        // sweep, or ahead of it, go to the second pass (2)
        const int j = rng_.below(m), kind = rng_.below(3);
        const bool behind = rng_.below(2);
        if (kind == 0) {
          save(j);
          pass[j] ^= 1;
        } else {
          const char to = static_cast<char>(pass[j] ^ 1);
          const double x = p_.jobs[j].slot_m[0];
          for (int k = 0; k < m; ++k) {
            if (cur[k] != cur[j]) continue;
            const double y = p_.jobs[k].slot_m[0];
            if (kind == 1 ? pass[k] == to : pass[k] != 0 || !(behind == up ? y < x : y > x)) continue;
            save(k);
            pass[k] = kind == 1 ? to : 1;
          }
          if (undo.empty()) continue;
        }
      } else if (r < 0.45) {
        const int j = rng_.below(m);
        const int c = cur[j] + (rng_.below(2) ? 1 : -1);
        if (!can(j, c)) continue;
        save(j);
        cur[j] = c;
      } else if (r < 0.75) {
        const int j = rng_.below(m);
        int k = -1;
        for (int tries = 0; tries < 12; ++tries) {
          const int cand = rng_.below(m);
          if (std::abs(cur[cand] - cur[j]) == 1) {
            k = cand;
            break;
          }
        }
        if (k < 0 || !can(j, cur[k]) || !can(k, cur[j])) continue;
        save(j);
        save(k);
        std::swap(cur[j], cur[k]);
      } else {
        // shift the boundaries between CAFEs c, c+1, …, c+len by one task each, all the
        // same way (an ejection chain passing work along the line)
        if (n < 2) continue;
        const int c0 = rng_.below(n - 1);
        const bool right = rng_.below(2);
        const int len = rng_.below(3) == 0 ? 1 + rng_.below(n - 1 - c0) : 1;
        bool okc = true;
        for (int step = 0; step < len && okc; ++step) {
          const int c = right ? c0 + step : c0 + len - 1 - step;
          int pick = -1;
          for (int j = 0; j < m; ++j) {
            // right: the last of c's tasks on the line (ties: the last by index), left: the first of c+1's
            if (right && cur[j] == c && (pick < 0 || p_.jobs[j].slot_m[0] >= p_.jobs[pick].slot_m[0])) pick = j;
            if (!right && cur[j] == c + 1 && (pick < 0 || p_.jobs[j].slot_m[0] < p_.jobs[pick].slot_m[0])) pick = j;
          }
          const int to = right ? c + 1 : c;
          if (pick < 0 || !can(pick, to)) {
            okc = false;
            break;
          }
          save(pick);
          cur[pick] = to;
        }
        if (!okc) {
          restore();
          continue;
        }
      }
      // a move that puts an `after` pair at one position in the wrong order along the sweep makes
      // a cycle: against a schedule it is refused (as its evaluation would be) without one
      double se = 0;
      const bool crossed = !two && cmk < kNoSchedule && std::any_of(undo.begin(), undo.end(), [&](const std::pair<int, int>& u) {
                             return uds.crosses_after(cur, up, u.first);
                           });
      const double mk = crossed ? kRefused : key(cur, &se);
      // simulated annealing on makespan + a small share of the CAFEs' finish times
      // (then plain descent with restarts from the best for the last part)
      const bool anneal = prog < kAnneal;
      const double temp = t_hi * std::pow(t_lo / t_hi, std::min(1.0, prog / kAnneal));
      const double delta = (mk - cmk) + 1e-3 * (se - cse) / n;
      if (anneal ? (delta <= 0 || (mk < kNoSchedule && rng_.uniform() < std::exp(-delta / temp)))
                 : !lex_less(cmk, cse, mk, se)) {
        cmk = mk;
        cse = se;
        if (lex_less(mk, se, bmk, bse)) {
          if (mk < bmk - 1e-9) since = 0;
          best = cur;
          best_pass = pass;
          bmk = mk;
          bse = se;
          if (bmk <= lb_ * (1 + 1e-9)) break;
        }
      } else {
        restore();
      }
      if (annealing && !anneal) {
        annealing = false;
        cur = best;
        pass = best_pass;
        cmk = key(cur, &cse);
        since = 0;
      }
      if (++since > 400 + 20 * m && !anneal) {
        // restart: perturb the best
        cur = best;
        pass = best_pass;
        const int kicks = 2 + rng_.below(4);
        for (int q = 0; q < kicks; ++q) {
          const int j = rng_.below(m);
          const int c = cur[j] + (rng_.below(2) ? 1 : -1);
          if (can(j, c)) cur[j] = c;
        }
        cmk = key(cur, &cse);
        since = 0;
      }
    }
    if (bmk >= kNoSchedule) continue;
    if (bmk < dir_mk[up]) dir_mk[up] = bmk, dir_best[up] = best, dir_pass[up] = best_pass;
    // realise: the trajectory evaluator in longest-path start order
    std::vector<double> start;
    if (two)
      tp.evaluate(best, best_pass, up, &start);
    else
      uds.evaluate(best, up, &start);
    Solution s;
    s.block = best;
    s.order.resize(m);
    std::iota(s.order.begin(), s.order.end(), 0);
    std::sort(s.order.begin(), s.order.end(), [&](int a, int b) {
      if (start[a] != start[b]) return start[a] < start[b];
      // ties: the first pass first, then the CAFE ahead in its pass's sweep
      if (best_pass[a] != best_pass[b]) return best_pass[a] < best_pass[b];
      const bool pass_up = (best_pass[a] == 0) == up;
      if (best[a] != best[b]) return pass_up ? best[a] > best[b] : best[a] < best[b];
      return a < b;
    });
    for (bool jit : {true, false}) offer(s, jit, eval(s, jit));
  }
}

bool Searcher::mutate(Solution& s) {
  const int m = p_.n_jobs;
  if (m == 0) return false;
  const double r = rng_.uniform();
  auto reassign = [&](int j) {
    const auto& bl = p_.jobs[j].blocks;
    if (bl.size() < 2) return false;
    std::vector<int> near;
    for (int b : bl)
      if (b != s.block[j] && std::abs(b - s.block[j]) <= 1) near.push_back(b);
    if (!near.empty() && rng_.uniform() < 0.8)
      s.block[j] = near[rng_.below(static_cast<int>(near.size()))];
    else {
      const int b = bl[rng_.below(static_cast<int>(bl.size()))];
      if (b == s.block[j]) return false;
      s.block[j] = b;
    }
    return true;
  };
  auto reinsert = [&](int from, int to) {
    to = std::clamp(to, 0, m - 1);
    if (from == to) return false;
    const int j = s.order[from];
    s.order.erase(s.order.begin() + from);
    s.order.insert(s.order.begin() + to, j);
    return true;
  };
  // one move in about seven: or-opt on a CAFE's route (takes a detour out of its sweep)
  if (rng_.uniform() < 0.15) {
    const int i = rng_.below(m);
    return reinsert(i, route_place(s, i));
  }
  if (p_.n_cafes > 1 && rng_.uniform() < 0.1) {
    // an ejection chain: the boundaries between CAFEs c0, c0+1, …, c0+len shifted by one
    // single-CAFE task each, all the same way, each put on its new CAFE's route
    const int n = p_.n_cafes;
    const int c0 = rng_.below(n - 1);
    const bool right = rng_.below(2);
    const int len = rng_.below(3) == 0 ? 1 + rng_.below(n - 1 - c0) : 1;
    bool any = false;
    for (int step = 0; step < len; ++step) {
      const int c = right ? c0 + step : c0 + len - 1 - step;
      const int from = right ? c : c + 1, to = right ? c + 1 : c;
      const int pick = boundary_task(s.block, from, to);
      if (pick < 0) break;
      s.block[pick] = to;
      const int i = static_cast<int>(std::find(s.order.begin(), s.order.end(), pick) - s.order.begin());
      reinsert(i, route_place(s, i));
      any = true;
    }
    return any;
  }
  if (r < 0.3) {
    return reassign(rng_.below(m));
  } else if (r < 0.5) {
    const int i = rng_.below(m);
    const int k = i + 1 + rng_.below(std::min(6, m));
    if (k >= m) return false;
    std::swap(s.order[i], s.order[k]);
    return true;
  } else if (r < 0.7) {
    const int i = rng_.below(m);
    return reinsert(i, i + rng_.below(21) - 10);
  } else if (r < 0.85) {
    const int i = rng_.below(m);
    const bool a = reassign(s.order[i]);
    const bool b = reinsert(i, i + rng_.below(11) - 5);
    return a || b;
  } else {
    // exchange the blocks of two jobs on neighbouring blocks, close in the order
    const int i = rng_.below(m);
    const int k = std::clamp(i + rng_.below(13) - 6, 0, m - 1);
    const int a = s.order[i], b = s.order[k];
    if (a == b || s.block[a] == s.block[b]) return false;
    if (!p_.jobs[a].allows(s.block[b]) || !p_.jobs[b].allows(s.block[a])) return false;
    std::swap(s.block[a], s.block[b]);
    return true;
  }
}

int Searcher::route_place(const Solution& s, int i) {
  const int m = p_.n_jobs;
  const int j = s.order[i];
  const double x = centre(p_.jobs[j]);
  const int c = s.block[j] + rng_.below(p_.jobs[j].crew);  // one of its CAFEs
  int lo = -1, hi = -1;  // in the order: the CAFE's nearest tasks below and above x on the line
  double xlo = -kInf, xhi = kInf;
  for (int q = 0; q < m; ++q) {
    const int k = s.order[q];
    if (k == j || s.block[k] > c || s.block[k] + p_.jobs[k].crew <= c) continue;
    const double xk = centre(p_.jobs[k]);
    if (xk <= x && xk > xlo) xlo = xk, lo = q;
    if (xk >= x && xk < xhi) xhi = xk, hi = q;
  }
  if (lo < 0 && hi < 0) return i;
  const bool after_lo = lo >= 0 && (hi < 0 || rng_.below(2));
  const int to = after_lo ? lo + 1 : hi;
  return i < to ? to - 1 : to;  // the places after i move up by one once j is taken out
}

void Searcher::lns() {
  if (!best_.found || p_.n_jobs < 2) return;
  Solution cur = best_.solution;
  const bool jit = best_.jit;
  Timetable ct = best_.timetable;
  long long since = 0;
  const int m = p_.n_jobs;
  while (!out_of_time()) {
    Solution cand = cur;
    if (!mutate(cand)) {
      budget_.spend(1.0);
      continue;
    }
    if (rng_.uniform() < 0.2) mutate(cand);
    const Timetable tt = eval(cand, jit);
    if (!tt.ok) continue;
    if (!better(ct, tt)) {
      cur = std::move(cand);
      ct = tt;
      if (better(tt, best_.timetable)) since = 0;
      offer(cur, jit, ct);
    }
    if (++since > 300 + 10 * m) {
      cur = best_.solution;
      for (int q = 0, kicks = 2 + rng_.below(4); q < kicks; ++q) mutate(cur);
      ct = eval(cur, jit);
      if (!ct.ok) {
        cur = best_.solution;
        ct = best_.timetable;
      }
      since = 0;
    }
  }
}

/// Shifts work off the CAFEs that finish last: each round, each of them hands its boundary
/// task to a neighbour finishing earlier, the tasks are re-sequenced by dispatching, and the
/// walk goes on from the result (the best is kept) until 8 rounds in a row bring nothing.
void Searcher::rebalance(long long rounds, double phase_end) {
  if (!best_.found) return;
  const int n = p_.n_cafes;
  if (n < 2) return;
  Solution cur = best_.solution;
  Timetable ct = best_.timetable;
  const bool jit = best_.jit;
  int fails = 0;
  for (long long r = 0; r < rounds && in_phase(phase_end) && fails < 8; ++r) {
    const std::vector<double> fin = finish_times(cur, ct);
    Solution cand = cur;
    bool moved = false;
    const double tol = 0.002 * ct.makespan_s;
    // the CAFEs finishing last (within tol of the makespan) give a task to their earlier neighbour
    for (int c = 0; c + 1 < n; ++c) {
      const bool right = fin[c] > fin[c + 1] + tol && fin[c] >= ct.makespan_s - tol;
      const bool left = fin[c + 1] > fin[c] + tol && fin[c + 1] >= ct.makespan_s - tol;
      if (!right && !left) continue;
      const int from = right ? c : c + 1, to = right ? c + 1 : c;
      const int pick = boundary_task(cand.block, from, to);
      if (pick < 0) continue;
      cand.block[pick] = to;
      moved = true;
    }
    if (!moved) break;
    cand.order = dispatch(cand.block);
    if (cand.order.empty()) break;  // cut short
    const Timetable tt = eval(cand, jit);
    if (tt.ok && !better(ct, tt)) {
      cur = std::move(cand);
      ct = tt;
      offer(cur, jit, ct);
      fails = 0;
    } else {
      // not better: apply the same shift to the candidate's finish times next round
      ++fails;
      if (tt.ok) {
        cur.block = cand.block;
        cur.order = cand.order;
        ct = tt;
        offer(cur, jit, ct);
      }
    }
  }
}

/// Evens out the CAFEs' finish times along the line. Each round goes over the pairs of neighbours
/// from left to right (with the finish times it expects after the moves so far): the one finishing
/// later hands the earlier one its boundary tasks (its single-CAFE tasks nearest the neighbour that
/// the neighbour may do) worth a random share, 5–40 %, of the difference, at least one; then the
/// tasks are re-sequenced by dispatching. The walk goes on from every result. After 8 rounds without
/// a shorter makespan it restarts from the best one — or, with `until_stall`, it ends there; else it
/// ends with the phase.
void Searcher::diffuse(double phase_end, bool until_stall) {
  const int m = p_.n_jobs, n = p_.n_cafes;
  if (!best_.found || n < 2) return;
  Solution cur = best_.solution;
  Timetable ct = best_.timetable;
  const bool jit = best_.jit;
  int stale = 0;
  std::vector<std::vector<int>> mine(n);  // per CAFE: its single-CAFE tasks by position
  while (in_phase(phase_end)) {
    std::vector<double> fin = finish_times(cur, ct);
    for (auto& v : mine) v.clear();
    for (int j = 0; j < m; ++j)
      if (p_.jobs[j].crew == 1) mine[cur.block[j]].push_back(j);
    for (auto& v : mine)
      std::sort(v.begin(), v.end(), [&](int a, int b) { return p_.jobs[a].slot_m[0] < p_.jobs[b].slot_m[0]; });
    Solution cand = cur;
    const double share = 0.05 + 0.35 * rng_.uniform();
    const double tol = 0.002 * ct.makespan_s;
    bool moved = false;
    for (int c = 0; c + 1 < n; ++c) {
      const double diff = fin[c] - fin[c + 1];
      if (std::abs(diff) <= tol) continue;
      const bool right = diff > 0;
      const int from = right ? c : c + 1, to = right ? c + 1 : c;
      std::vector<int>& v = mine[from];
      double given = 0;
      while (!v.empty()) {
        // the boundary task, or the next one inwards that `to` may do (a few at most)
        int at = -1;
        for (int q = 0; q < std::min<int>(8, static_cast<int>(v.size())) && at < 0; ++q) {
          const int k = right ? static_cast<int>(v.size()) - 1 - q : q;
          if (p_.jobs[v[k]].allows(to)) at = k;
        }
        if (at < 0) break;
        const int j = v[at];
        const double w = p_.processing_s(p_.jobs[j]);
        if (given > 0 && given + 0.5 * w > share * std::abs(diff)) break;
        v.erase(v.begin() + at);
        cand.block[j] = to;
        if (right) mine[to].insert(mine[to].begin(), j);
        else mine[to].push_back(j);
        given += w;
        moved = true;
      }
      fin[from] -= given;
      fin[to] += given;
    }
    if (!moved) break;
    cand.order = dispatch(cand.block);
    if (cand.order.empty()) break;  // cut short
    const double before_s = best_.timetable.makespan_s;
    const Timetable tt = eval(cand, jit);
    if (tt.ok) {
      cur = std::move(cand);
      ct = tt;
      offer(cur, jit, ct);
    }
    if (best_.timetable.makespan_s < before_s - 1e-9 * before_s) {
      stale = 0;
    } else if (++stale >= 8) {
      if (until_stall) break;
      cur = best_.solution;
      ct = best_.timetable;
      stale = 0;
    }
  }
}

bool Searcher::branch_and_bound(long long nodes, double phase_end) {
  const int m = p_.n_jobs, n = p_.n_cafes;
  const Bounds bd = lower_bounds(p_);
  std::vector<double> proc(m);
  for (int j = 0; j < m; ++j) proc[j] = p_.processing_s(p_.jobs[j]);
  std::vector<int> seq, blk(m, 0);
  std::vector<JobTime> times(m);
  std::vector<char> done(m, 0);
  long long left = nodes;
  const bool jit = best_.found ? best_.jit : true;
  bool cut = false;
  std::function<void(const Sgs&, double)> dfs = [&](const Sgs& s, double mk) {
    if (left-- <= 0 || !in_phase(phase_end)) {
      cut = true;
      return;
    }
    if (static_cast<int>(seq.size()) == m) {
      Solution sol;
      sol.block = blk;
      sol.order = seq;
      offer(sol, jit, eval(sol, jit));
      return;
    }
    // bound
    double bound = mk;
    double work = 0, busy = 0;
    for (int c = 0; c < n; ++c) busy += s.busy_until(c);
    for (int j = 0; j < m; ++j) {
      if (done[j]) continue;
      double est = bd.head_s[j];
      for (int q : p_.jobs[j].preds)
        if (done[q]) est = std::max(est, times[q].end_s);
      double free = kInf;
      for (int b : p_.jobs[j].blocks) {
        double f = 0;
        for (int i = 0; i < p_.jobs[j].crew; ++i) f = std::max(f, s.busy_until(b + i));
        free = std::min(free, f);
      }
      bound = std::max(bound, std::max(est, free) + proc[j] + bd.tail_s[j]);
      work += p_.jobs[j].crew * proc[j];
    }
    bound = std::max(bound, (busy + work) / n);
    if (best_.found && best_.timetable.tardiness_s <= 0 && bound >= best_.timetable.makespan_s - 1e-9) return;
    // children, most promising first
    struct Child {
      double end;
      int j, b;
    };
    std::vector<Child> kids;
    for (int j = 0; j < m; ++j) {
      if (done[j]) continue;
      bool ready = true;
      for (int q : p_.jobs[j].preds) ready = ready && done[q];
      if (!ready) continue;
      for (int b : p_.jobs[j].blocks) {
        double f = 0;
        for (int i = 0; i < p_.jobs[j].crew; ++i) f = std::max(f, s.busy_until(b + i));
        kids.push_back({f, j, b});
      }
    }
    std::sort(kids.begin(), kids.end(), [](const Child& a, const Child& b) {
      if (a.end != b.end) return a.end < b.end;
      if (a.j != b.j) return a.j < b.j;
      return a.b < b.b;
    });
    for (const Child& k : kids) {
      Sgs child(s);
      double est = p_.jobs[k.j].release_s;
      for (int q : p_.jobs[k.j].preds) est = std::max(est, times[q].end_s);
      JobTime jt;
      ++evals_;
      budget_.count(1.0);
      if (!child.step(k.j, k.b, est, jit, jt)) continue;
      if (jt.end_s > p_.jobs[k.j].due_s + 1e-9) continue;
      done[k.j] = 1;
      blk[k.j] = k.b;
      times[k.j] = jt;
      seq.push_back(k.j);
      dfs(child, std::max(mk, jt.end_s));
      seq.pop_back();
      done[k.j] = 0;
      if (optimal() || out_of_time()) {
        cut = cut || !optimal();
        return;
      }
    }
  };
  Sgs root(p_);
  root.begin(false);
  dfs(root, 0.0);
  return !cut;
}

void Searcher::exact(double phase_end) {
  const Bounds base = lower_bounds(p_);
  const double incumbent = best_.found && best_.timetable.tardiness_s <= 0 ? best_.timetable.makespan_s : kInf;
  const double node_work = std::max(1.0, p_.n_jobs * p_.n_cafes / 16.0);
  const ExactResult r = exact_search(p_, base, incumbent, lb_, [&](long long nodes) {
    budget_.spend(nodes * node_work);
    return out_of_time() || budget_.fraction() >= phase_end;
  });
  if (r.found) {
    // realise: the timetable evaluator in the order of the exact start times
    Solution s;
    s.block = r.cafe;
    s.order.resize(p_.n_jobs);
    std::iota(s.order.begin(), s.order.end(), 0);
    std::sort(s.order.begin(), s.order.end(), [&](int a, int b) {
      return r.start_s[a] != r.start_s[b] ? r.start_s[a] < r.start_s[b] : a < b;
    });
    for (bool jit : {true, false}) offer(s, jit, eval(s, jit));
  }
  lb_ = std::max(lb_, r.lower_bound_s);
}

void Searcher::canonical_order() {
  for (int round = 0; round < kCanonicalRounds; ++round) {
    const Solution& s = best_.solution;
    std::vector<int> rank(p_.n_jobs);
    for (int k = 0; k < p_.n_jobs; ++k) rank[s.order[k]] = k;
    Solution c = s;
    std::stable_sort(c.order.begin(), c.order.end(), [&](int a, int b) {
      const double sa = best_.timetable.jobs[a].start_s, sb = best_.timetable.jobs[b].start_s;
      return sa != sb ? sa < sb : rank[a] < rank[b];
    });
    if (c.order == s.order) return;  // its own start order already
    Timetable tt = sgs_.run(c, best_.jit, false);
    ++evals_;
    if (!tt.ok || better(best_.timetable, tt)) return;  // worse: the best stays as it is
    best_.solution = std::move(c);
    best_.timetable = std::move(tt);
  }
}

SearchResult Searcher::run() {
  // starts: the warm starts (each evaluated in full whatever the budget says), then the zone partitions
  // (upward, downward); the same assignments also sequenced by dispatching (each CAFE in turn
  // takes its assigned task that can start first; once per assignment: without crews both zone
  // partitions have the same); each made only when there is time for it
  const int warm = static_cast<int>(opt_.warm_starts.size());
  // too few evaluations for the local search to get anywhere (large problems)?
  const bool few = evaluations_in_budget() < 10.0 * p_.n_jobs;
  std::vector<std::vector<int>> dispatched;
  for (int k = 0; k < warm + 2 && (k < warm || !(best_.found && out_of_time())); ++k) {
    const Solution s = k < warm ? opt_.warm_starts[k] : initial_solution(p_, k == warm, few && k > warm);
    const bool again = std::find(dispatched.begin(), dispatched.end(), s.block) != dispatched.end();
    if (!again) dispatched.push_back(s.block);
    std::optional<Solution> by_dispatch;
    for (bool jit : {true, false}) {
      const bool must = k < warm;  // a warm start's own schedules (either departure rule)
      if (best_.found && out_of_time() && !must) break;
      offer(s, jit, eval(s, jit, must));
      if (out_of_time()) break;
      if (again) continue;
      if (!by_dispatch) {
        by_dispatch = s;
        by_dispatch->order = dispatch(s.block);
      }
      if (by_dispatch->order.empty()) break;  // cut short
      offer(*by_dispatch, jit, eval(*by_dispatch, jit));
    }
  }
  // small problems: the whole tree of serial schedules first; when it is gone through,
  // nothing else can find more
  const bool complete = opt_.exact && p_.n_jobs <= 8 && p_.n_cafes <= 4 && branch_and_bound(300000, 0.5);
  if (!complete) {
    // QCSP-like problems: the unidirectional search, then (up to 40 tasks: beyond, its tree is
    // out of reach on the QCSP benchmark) the exact mode with the rest of the time, which proves
    // the best optimal or improves on it; without the exact mode the unidirectional search finds
    // more than the local search after it, which keeps only the last 3 %
    const bool small = opt_.exact && exact_applies(p_) && p_.n_jobs <= 40;
    if (p_.qcsp_like()) uds_search(small ? 0.3 : 0.97);
    if (small && !optimal() && !out_of_time()) exact(1.0);
    if (!p_.qcsp_like()) {
      if (few) {
        // the finish times evened out until that stalls, the critical CAFEs' loads shifted until
        // that stalls, then the evening out with restarts for the rest of the phase
        diffuse(0.9, true);
        rebalance(std::numeric_limits<long long>::max(), 0.9);
        diffuse(0.9, false);
      } else {
        rebalance(60, 0.2);
      }
    }
    lns();
  }
  if (!budget_.stopped()) budget_.stop(StopReason::exhausted);
  if (best_.found) {
    sgs_.abort_on(nullptr);
    // (against the clock only when its rounds take at most 2 % of the limit)
    if (p_.n_jobs <= kCanonicalJobs &&
        (budget_.deterministic() || kCanonicalRounds * longest_eval_s_ <= 0.02 * budget_.time_limit_s()))
      canonical_order();
    best_.timetable = sgs_.run(best_.solution, best_.jit, true);
  }
  best_.evaluations = evals_;
  best_.lower_bound_s = lb_;
  return best_;
}

}  // namespace

Solution initial_solution(const Problem& p, bool upward, bool crews_by_side) {
  const int m = p.n_jobs, n = p.n_cafes;
  Solution s;
  s.block.assign(m, 0);
  s.order.resize(m);
  if (m == 0) return s;
  std::vector<int> idx(m);
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) {
    const double ca = centre(p.jobs[a]), cb = centre(p.jobs[b]);
    return ca != cb ? ca < cb : a < b;
  });
  double total = 0;
  for (int j = 0; j < m; ++j) total += p.jobs[j].crew * p.processing_s(p.jobs[j]);
  const double share = total > 0 ? total / n : 1.0;
  double cum = 0;
  for (int r = 0; r < m; ++r) {
    const int j = idx[r];
    const Job& job = p.jobs[j];
    const double w = job.crew * p.processing_s(job);
    const double mid = total > 0 ? cum + w / 2 : (r + 0.5) / m * share * n;
    cum += w;
    const int c = std::clamp(static_cast<int>(std::floor(mid / share)), 0, n - 1);
    // a crew: the block around the task's CAFE, or the one on the side of the CAFE's share the
    // task lies on, so that the partner comes from the nearer neighbour
    const int want = std::clamp(!crews_by_side || job.crew == 1 ? c - (job.crew - 1) / 2
                                                                : static_cast<int>(std::lround(mid / share - 0.5 * job.crew)),
                                0, n - job.crew);
    int pick = job.blocks[0];
    for (int b : job.blocks)
      if (std::abs(b - want) < std::abs(pick - want)) pick = b;
    s.block[j] = pick;
  }
  // estimated start along each block's sweep, then a global order by that estimate
  std::vector<double> est(m, 0.0);
  std::vector<std::vector<int>> per(n);
  for (int j = 0; j < m; ++j) per[s.block[j]].push_back(j);
  for (int c = 0; c < n; ++c) {
    auto& v = per[c];
    std::sort(v.begin(), v.end(), [&](int a, int b) {
      const double ca = centre(p.jobs[a]), cb = centre(p.jobs[b]);
      if (ca != cb) return upward ? ca < cb : ca > cb;
      return a < b;
    });
    double t = p.ready_s[c], x = p.x0_m[c];
    for (int j : v) {
      t += p.travel_s(std::abs(centre(p.jobs[j]) - x));
      t = std::max(t, p.jobs[j].release_s);
      est[j] = t;
      t += p.processing_s(p.jobs[j]);
      x = centre(p.jobs[j]);
    }
  }
  std::iota(s.order.begin(), s.order.end(), 0);
  std::sort(s.order.begin(), s.order.end(), [&](int a, int b) {
    if (est[a] != est[b]) return est[a] < est[b];
    if (s.block[a] != s.block[b]) return upward ? s.block[a] > s.block[b] : s.block[a] < s.block[b];
    return a < b;
  });
  return s;
}

namespace {

/// Indices 0..n−1 of which some are removed: the nearest kept one at or to either side of an
/// index (union–find with path halving, amortised near-constant time).
class Survivors {
 public:
  explicit Survivors(int n) : right_(n + 1), left_(n + 1) {
    std::iota(right_.begin(), right_.end(), 0);  // right_[n]: none
    std::iota(left_.begin(), left_.end(), 0);    // left_[k + 1] stands for k, left_[0]: none
  }
  void remove(int k) {
    right_[k] = k + 1;
    left_[k + 1] = k;
  }
  /// The least kept index ≥ k, or n.
  int at_or_right(int k) {
    while (right_[k] != k) k = right_[k] = right_[right_[k]];
    return k;
  }
  /// The largest kept index ≤ k, or −1.
  int at_or_left(int k) {
    int s = k + 1;
    while (left_[s] != s) s = left_[s] = left_[left_[s]];
    return s - 1;
  }

 private:
  std::vector<int> right_, left_;
};

}  // namespace

DispatchState::DispatchState(const Problem& p, const std::vector<int>& block)
    : p_(p), block_(block), t_(p.ready_s), x_(p.x0_m), end_(p.n_jobs, 0.0), done_(p.n_jobs, 0) {}

double DispatchState::start_of(int j, bool placed_preds_only) const {
  const Job& job = p_.jobs[j];
  double e = job.release_s;
  for (int q : job.preds) {
    if (done_[q]) e = std::max(e, end_[q]);
    else if (!placed_preds_only) return kInf;
  }
  for (int i = 0; i < job.crew; ++i) {
    const int c = block_[j] + i;
    e = std::max(e, t_[c] + p_.travel_s(std::abs(job.slot_m[i] - x_[c])));
  }
  return e;
}

void DispatchState::place(int j, double start_s) {
  const Job& job = p_.jobs[j];
  done_[j] = 1;
  end_[j] = start_s + p_.processing_s(job);
  for (int i = 0; i < job.crew; ++i) {
    t_[block_[j] + i] = end_[j];
    x_[block_[j] + i] = job.slot_to_m[i];
  }
}

std::vector<int> replay_order(const Problem& p, const std::vector<int>& block, const std::vector<std::vector<int>>& seq) {
  const int m = p.n_jobs, n = p.n_cafes;
  auto member = [&](int c, int j) { return c >= block[j] && c < block[j] + p.jobs[j].crew; };
  std::vector<std::vector<int>> holders(m);  // per task: the members whose sequence holds it
  for (int c = 0; c < n; ++c)
    for (int j : seq[c])
      if (member(c, j) && std::find(holders[j].begin(), holders[j].end(), c) == holders[j].end()) holders[j].push_back(c);
  DispatchState st(p, block);
  for (int j = 0; j < m; ++j)
    if (holders[j].empty()) st.skip(j);
  std::vector<std::size_t> next(n, 0);
  auto next_of = [&](int c) {  // c's next task in its sequence that it does and that is not placed, or −1
    while (next[c] < seq[c].size() && (st.placed(seq[c][next[c]]) || !member(c, seq[c][next[c]]))) ++next[c];
    return next[c] < seq[c].size() ? seq[c][next[c]] : -1;
  };
  auto ready = [&](int j) {
    for (int c : holders[j])
      if (next_of(c) != j) return false;
    return std::isfinite(st.start_of(j));
  };
  std::vector<int> order;
  for (;;) {
    int go = -1, go_c = -1, wait = -1, wait_c = -1;
    for (int c = 0; c < n; ++c) {
      const int j = next_of(c);
      if (j < 0) continue;
      if (ready(j)) {
        if (go_c < 0 || st.free_at(c) < st.free_at(go_c)) go = j, go_c = c;
      } else if (wait_c < 0 || st.free_at(c) < st.free_at(wait_c)) {
        wait = j, wait_c = c;
      }
    }
    if (go < 0) go = wait;
    if (go < 0) break;
    st.place(go, st.start_of(go, true));  // a task forced out of turn: after its placed predecessors
    order.push_back(go);
  }
  return order;
}

std::vector<int> dispatch_order(const Problem& p, const std::vector<int>& block, const std::function<bool()>& stop) {
  const int m = p.n_jobs, n = p.n_cafes;
  // per CAFE: the tasks it is a member of, by the position of its slot (ties by task index)
  struct Entry {
    double x_m;
    int job;
  };
  std::vector<std::vector<Entry>> mine(n);
  std::vector<int> first_slot(m + 1, 0);  // slot (j, i) is first_slot[j] + i
  for (int j = 0; j < m; ++j) {
    first_slot[j + 1] = first_slot[j] + p.jobs[j].crew;
    for (int i = 0; i < p.jobs[j].crew; ++i) mine[block[j] + i].push_back({p.jobs[j].slot_m[i], j});
  }
  std::vector<int> entry_of(first_slot[m]);  // slot → its index in its CAFE's list
  std::vector<Survivors> kept;
  kept.reserve(n);
  for (int c = 0; c < n; ++c) {
    std::sort(mine[c].begin(), mine[c].end(),
              [](const Entry& a, const Entry& b) { return a.x_m != b.x_m ? a.x_m < b.x_m : a.job < b.job; });
    for (int k = 0; k < static_cast<int>(mine[c].size()); ++k) {
      const int j = mine[c][k].job;
      entry_of[first_slot[j] + (c - block[j])] = k;
    }
    kept.emplace_back(static_cast<int>(mine[c].size()));
  }
  DispatchState st(p, block);
  std::vector<char> blocked(n, 0);
  std::vector<int> left(n, 0);  // per CAFE: its tasks not yet placed
  for (int k = 0; k < n; ++k) left[k] = static_cast<int>(mine[k].size());
  std::vector<int> order;
  order.reserve(m);
  auto take = [&](int j, double e) {
    st.place(j, e);
    for (int i = 0; i < p.jobs[j].crew; ++i) {
      const int c = block[j] + i;
      --left[c];
      kept[c].remove(entry_of[first_slot[j] + i]);
      blocked[c] = 0;
    }
    order.push_back(j);
  };
  for (long long step = 1; static_cast<int>(order.size()) < m; ++step) {
    if (stop && step % 64 == 0 && stop()) return {};
    int c = -1;
    for (int k = 0; k < n; ++k) {
      if (blocked[k] || left[k] == 0) continue;
      if (c < 0 || st.free_at(k) < st.free_at(c)) c = k;
    }
    if (c < 0) {
      // everyone waits for an unscheduled predecessor elsewhere: take the first ready job
      for (int j : p.topo)
        if (!st.placed(j) && std::isfinite(st.start_of(j))) {
          take(j, st.start_of(j));
          break;
        }
      std::fill(blocked.begin(), blocked.end(), 0);
      continue;
    }
    // c's task that can start first (ties: the lowest index), searched outwards from where c
    // stands: a task d away cannot start before t + d / v
    const std::vector<Entry>& v = mine[c];
    const int size = static_cast<int>(v.size());
    const double x = st.at_m(c), t = st.free_at(c);
    const auto split = std::lower_bound(v.begin(), v.end(), x, [](const Entry& a, double y) { return a.x_m < y; });
    int lo = kept[c].at_or_left(static_cast<int>(split - v.begin()) - 1);
    int hi = kept[c].at_or_right(static_cast<int>(split - v.begin()));
    int best = -1;
    double be = kInf;
    while (lo >= 0 || hi < size) {
      const double dl = lo >= 0 ? x - v[lo].x_m : kInf, dh = hi < size ? v[hi].x_m - x : kInf;
      const bool low = dl <= dh;
      if (t + std::min(dl, dh) / p.speed_mps > be + 1e-12) break;
      const int j = v[low ? lo : hi].job;
      const double e = st.start_of(j);
      if (e < be - 1e-12 || (e <= be + 1e-12 && j < best)) be = e, best = j;
      if (low) lo = kept[c].at_or_left(lo - 1);
      else hi = kept[c].at_or_right(hi + 1);
    }
    if (best < 0) {
      blocked[c] = 1;
      continue;
    }
    take(best, be);
  }
  return order;
}

double evaluation_work(const Problem& problem) {
  double w = 0;
  for (const Job& j : problem.jobs) w += j.crew;
  return std::max(1.0, w);
}

SearchResult search(const Problem& problem, double lower_bound_s, const SearchOptions& options, Budget& budget) {
  Searcher s(problem, lower_bound_s, options, budget);
  return s.run();
}

}  // namespace cafes::engine
