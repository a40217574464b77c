#include "cafes/planner/motion/plan.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "cafes/core/error.hpp"
#include "cafes/core/parallel.hpp"
#include "cafes/planner/motion/engine/bounds.hpp"
#include "cafes/planner/motion/engine/budget.hpp"
#include "cafes/planner/motion/engine/problem.hpp"
#include "cafes/planner/motion/engine/search.hpp"
#include "cafes/planner/motion/schedule.hpp"

namespace cafes {

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::optimal: return "optimal";
    case PlanStatus::feasible: return "feasible";
    case PlanStatus::infeasible: return "infeasible";
    case PlanStatus::timeout: return "timeout";
  }
  return "?";
}

const char* to_string(StopReason reason) {
  switch (reason) {
    case StopReason::none: return "none";
    case StopReason::optimal: return "optimal";
    case StopReason::time_limit: return "time-limit";
    case StopReason::work_limit: return "work-limit";
    case StopReason::cancelled: return "cancelled";
    case StopReason::exhausted: return "exhausted";
  }
  return "?";
}

WarmStart warm_start_from(const Schedule& schedule) {
  WarmStart w;
  for (const CafeSchedule& c : schedule.cafes) {
    std::vector<const ScheduledTask*> ts;
    for (const ScheduledTask& t : c.tasks) ts.push_back(&t);
    std::stable_sort(ts.begin(), ts.end(), [](const ScheduledTask* a, const ScheduledTask* b) { return a->start_s < b->start_s; });
    WarmStart::Cafe wc;
    wc.id = c.id;
    for (const ScheduledTask* t : ts)
      if (wc.tasks.empty() || wc.tasks.back() != t->task) {
        wc.tasks.push_back(t->task);
        wc.start_s.push_back(t->start_s);
      }
    w.cafes.push_back(std::move(wc));
  }
  return w;
}

namespace {

/// The share of the time limit the lower bounds may take before the search.
constexpr double kBoundShare = 0.2;

/// The engine solutions a warm start describes, repaired to be valid for `p`: each task
/// on the block its listing CAFEs form (or the eligible block nearest to them, or its
/// block in `fallback` when no CAFE lists it); the priority list by replaying the per-CAFE
/// sequences as dispatching does (engine::replay_order), so that a schedule made by
/// dispatching comes back in its own order, and, when every listed task has a start time,
/// a second one in the order of those (ties: the replay's), which gives back a schedule whose
/// priority list the search made its start order (engine/search.cpp); the tasks nobody lists
/// keep their place in `fallback`'s order.
std::vector<engine::Solution> warm_solutions(const Scenario& sc, const engine::Problem& p, const WarmStart& w,
                                             const engine::Solution& fallback) {
  const int m = p.n_jobs, n = p.n_cafes;
  std::unordered_map<std::string, int> cafe_of, task_of;
  for (int c = 0; c < n; ++c) cafe_of.emplace(sc.cafes[c].id, c);
  for (int j = 0; j < m; ++j) task_of.emplace(sc.tasks[j].id, j);
  std::vector<std::vector<int>> seq(n);       // per CAFE: listed jobs in order (no repeats)
  std::vector<std::vector<int>> listed_by(m);  // per job: the CAFEs listing it
  std::vector<double> when(m, std::numeric_limits<double>::infinity());  // per job: its earliest listed start
  bool timed = true;                            // every listed job has one
  for (const WarmStart::Cafe& wc : w.cafes) {
    CAFES_REQUIRE(wc.start_s.empty() || wc.start_s.size() == wc.tasks.size(),
                  "warm start of " << wc.id << ": " << wc.start_s.size() << " start times for " << wc.tasks.size() << " tasks");
    const auto ci = cafe_of.find(wc.id);
    if (ci == cafe_of.end()) continue;
    const int c = ci->second;
    for (std::size_t i = 0; i < wc.tasks.size(); ++i) {
      const auto ti = task_of.find(wc.tasks[i]);
      if (ti == task_of.end()) continue;
      const int j = ti->second;
      if (wc.start_s.empty() || !std::isfinite(wc.start_s[i])) timed = false;
      else when[j] = std::min(when[j], wc.start_s[i]);
      if (std::find(listed_by[j].begin(), listed_by[j].end(), c) != listed_by[j].end()) continue;
      listed_by[j].push_back(c);
      seq[c].push_back(j);
    }
  }
  engine::Solution s;
  s.block = fallback.block;
  for (int j = 0; j < m; ++j) {
    if (listed_by[j].empty()) continue;
    const engine::Job& job = p.jobs[j];
    const double mean = std::accumulate(listed_by[j].begin(), listed_by[j].end(), 0.0) / listed_by[j].size();
    const double want = mean - (job.crew - 1) / 2.0;  // the block centred on the listing CAFEs
    int pick = job.blocks[0];
    for (int b : job.blocks)
      if (std::abs(b - want) < std::abs(pick - want)) pick = b;
    s.block[j] = pick;
  }
  // the replay: rank[j] = when j is placed (−1: nobody lists it)
  std::vector<double> rank(m, -1.0);
  const std::vector<int> replayed = engine::replay_order(p, s.block, seq);
  for (std::size_t k = 0; k < replayed.size(); ++k) rank[replayed[k]] = static_cast<double>(k);
  // the listed jobs in the order of `listed` (from 0), those nobody lists in their place in
  // the fallback order, after the listed ones that precede them there
  auto with_fallback = [&](const std::vector<double>& listed) {
    std::vector<double> key(m);
    double last = -1;
    for (int j : fallback.order) {
      if (listed[j] >= 0) last = std::max(last, listed[j]);
      key[j] = listed[j] >= 0 ? listed[j] : last + 0.5;
    }
    std::vector<int> order = fallback.order;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
    return order;
  };
  s.order = with_fallback(rank);
  std::vector<engine::Solution> out{s};
  if (!timed || replayed.empty()) return out;
  // by the start times: ranks again, from the replay's order sorted by them
  std::vector<int> by_time = replayed;
  std::stable_sort(by_time.begin(), by_time.end(), [&](int a, int b) { return when[a] < when[b]; });
  for (std::size_t k = 0; k < by_time.size(); ++k) rank[by_time[k]] = static_cast<double>(k);
  s.order = with_fallback(rank);
  if (s.order != out[0].order) out.push_back(s);
  return out;
}

}  // namespace

int hardware_plan_threads() { return std::min(resolve_jobs(0), kMaxPlanThreads); }

PlanResult plan(const Scenario& scenario, const PlanOptions& options) {
  using Clock = engine::Budget::Clock;
  const auto t0 = Clock::now();
  CAFES_REQUIRE(options.threads >= 1 && options.threads <= kMaxPlanThreads, "threads = " << options.threads);
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  PlanResult r;
  r.commands.assign(scenario.cafes.size(), {});
  r.tasks.assign(scenario.tasks.size(), {});
  engine::CompileResult cr = engine::compile(scenario, options.stagger_s);
  if (cr.infeasible) {
    r.status = PlanStatus::infeasible;
    r.reason = cr.reason;
    r.elapsed_s = elapsed();
    return r;
  }
  const engine::Problem& p = cr.problem;
  const engine::Bounds bd = engine::lower_bounds(p);
  // the expensive bounds get a fifth of the limit (or until a cancellation): then they return
  // what they have proven, and the search has the rest. Under a work limit they run to the
  // end, so that the bound, and the search it may cut short, are the same on any machine.
  const double bounds_until_s = options.effort > 0 ? INFINITY : kBoundShare * options.time_limit_s;
  r.lower_bound_s = engine::strong_bounds(p, bd, [&] {
                      return elapsed() >= bounds_until_s || (options.terminate && options.terminate());
                    }).lower_bound_s;
  if (bd.violated_due >= 0) {
    const int j = bd.violated_due;
    std::ostringstream os;
    os.precision(6);
    os << "task '" << scenario.tasks[j].id << "': due time " << p.jobs[j].due_s
       << " s cannot be met: it cannot end before " << bd.head_s[j] + p.processing_s(p.jobs[j])
       << " s (release, travel from the nearest eligible CAFE, predecessors)";
    r.status = PlanStatus::infeasible;
    r.reason = os.str();
    r.elapsed_s = elapsed();
    return r;
  }
  if (p.n_jobs == 0) {
    r.status = PlanStatus::optimal;
    r.stopped = StopReason::optimal;
    r.elapsed_s = elapsed();
    return r;
  }
  // the work limit: effort × about a second's worth of evaluations on this size
  const double work_limit = options.effort > 0 ? options.effort * engine::kWorkPerSecond : 0.0;
  const bool deterministic = work_limit > 0;
  const int n_searches = options.threads;
  // what the searches share: the best makespan so far, each one's evaluations, and a stop
  // that one sets for the others (see PlanOptions::threads)
  std::atomic<double> best{INFINITY};
  std::vector<std::atomic<long long>> evaluations(static_cast<std::size_t>(n_searches));
  std::atomic<bool> stop_all{false};
  auto report = [&] {
    if (!options.on_progress) return;
    long long evals = 0;
    for (const auto& e : evaluations) evals += e.load(std::memory_order_relaxed);
    options.on_progress({elapsed(), options.time_limit_s, best.load(), r.lower_bound_s, evals});
  };
  std::vector<engine::Solution> warm;
  if (options.warm_start) warm = warm_solutions(scenario, p, *options.warm_start, engine::initial_solution(p, true));
  struct Run {
    engine::SearchResult result;
    StopReason stopped = StopReason::none;
  };
  std::vector<Run> runs(static_cast<std::size_t>(n_searches));
  // a run that proved its best or went through its whole tree: nothing left for it to find
  auto final = [](const Run& run) {
    return run.stopped == StopReason::optimal || run.stopped == StopReason::exhausted;
  };
  // the searches' window: from now to the limit (their phases are shares of it, whatever the
  // bounds took)
  const auto search_t0 = Clock::now();
  const double search_limit_s = std::max(0.0, options.time_limit_s - elapsed());
  // search k; the first one on this thread, reporting progress
  auto run_search = [&](int k) {
    auto& evals = evaluations[static_cast<std::size_t>(k)];
    engine::Budget budget(search_t0, search_limit_s, work_limit,
                          [&] { return stop_all.load(std::memory_order_relaxed) || (options.terminate && options.terminate()); });
    budget.on_tick(
        [&] {
          evals.store(budget.evaluations(), std::memory_order_relaxed);
          if (k == 0) report();
        },
        std::max(0.01, options.progress_interval_s));
    engine::SearchOptions so;
    // the first search has the seed's stream, the others streams of their own
    so.seed = k == 0 ? options.seed : options.seed ^ (0xD1B54A32D192ED03ull * static_cast<std::uint64_t>(k));
    so.exact = k == 0;
    so.two_pass = k > 0;
    so.warm_starts = warm;
    so.on_improve = [&](double mk) {
      evals.store(budget.evaluations(), std::memory_order_relaxed);
      double b = best.load();
      while (mk < b && !best.compare_exchange_weak(b, mk)) {
      }
      if (k == 0) report();
    };
    Run& run = runs[static_cast<std::size_t>(k)];
    run.result = engine::search(p, r.lower_bound_s, so, budget);
    run.stopped = budget.reason();
    evals.store(run.result.evaluations, std::memory_order_relaxed);
    // with a time limit the first one's end is everyone's, and so is a proof; under a work
    // limit only the first one's proof or its whole tree gone through ends the others (its
    // result is then taken, whenever they stopped)
    if (deterministic ? k == 0 && final(run) : k == 0 || run.stopped == StopReason::optimal) stop_all = true;
  };
  std::vector<std::exception_ptr> failed(static_cast<std::size_t>(n_searches));
  auto guarded = [&](int k) {
    try {
      run_search(k);
    } catch (...) {
      failed[static_cast<std::size_t>(k)] = std::current_exception();
      stop_all = true;
    }
  };
  report();
  {
    std::vector<std::thread> others;
    for (int k = 1; k < n_searches; ++k) others.emplace_back(guarded, k);
    guarded(0);
    for (std::thread& t : others) t.join();
  }
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
  // the best (ties: the first); the first's own when it proved it or went through its tree,
  // so that the result does not depend on when the others were stopped
  std::size_t win = 0;
  for (std::size_t k = 1; k < runs.size() && !final(runs[0]); ++k) {
    const engine::SearchResult& c = runs[k].result;
    if (c.found && (!runs[win].result.found || engine::better(c.timetable, runs[win].result.timetable))) win = k;
  }
  r.evaluations = 0;
  r.searches = n_searches;
  r.best_search = static_cast<int>(win);
  r.stopped = runs[0].stopped;
  for (const Run& run : runs) {
    r.evaluations += run.result.evaluations;
    r.lower_bound_s = std::max(r.lower_bound_s, run.result.lower_bound_s);  // the exact mode may prove more
    if (run.stopped == StopReason::optimal) r.stopped = StopReason::optimal;
  }
  const engine::SearchResult& sr = runs[win].result;
  if (!sr.found) {
    r.status = PlanStatus::timeout;
    r.reason = r.stopped == StopReason::cancelled ? "cancelled before a conflict-free schedule was found"
                                                  : "no conflict-free schedule found within the search budget";
    r.elapsed_s = elapsed();
    return r;
  }
  const engine::Timetable& tt = sr.timetable;
  if (tt.tardiness_s > 0) {
    r.status = PlanStatus::timeout;
    std::ostringstream os;
    for (int j = 0; j < p.n_jobs; ++j)
      if (tt.jobs[j].end_s > p.jobs[j].due_s) {
        os << "task '" << scenario.tasks[j].id << "': no schedule found that meets its due time " << p.jobs[j].due_s
           << " s (best found ends it at " << tt.jobs[j].end_s << " s)";
        break;
      }
    r.reason = os.str();
    r.elapsed_s = elapsed();
    return r;
  }
  r.makespan_s = tt.makespan_s;
  r.commands = tt.commands;
  for (int j = 0; j < p.n_jobs; ++j) {
    TaskTiming& t = r.tasks[j];
    const int b = sr.solution.block[j];
    for (int i = 0; i < p.jobs[j].crew; ++i) t.cafes.push_back(b + i);
    t.start_s = tt.jobs[j].start_s;
    t.end_s = tt.jobs[j].end_s;
    t.pick_end_s = tt.jobs[j].pick_end_s;
    t.place_start_s = tt.jobs[j].place_start_s;
  }
  // a bound is never above a schedule's makespan; rounding noise aside, the verifier checks it
  if (r.lower_bound_s > r.makespan_s && r.lower_bound_s <= r.makespan_s * (1 + 1e-12)) r.lower_bound_s = r.makespan_s;
  r.status = r.makespan_s <= r.lower_bound_s * (1 + 1e-9) ? PlanStatus::optimal : PlanStatus::feasible;
  r.elapsed_s = elapsed();
  return r;
}

}  // namespace cafes
