#include "cafes/planner/motion/plan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "cafes/planner/motion/engine/problem.hpp"
#include "cafes/planner/motion/engine/search.hpp"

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

PlanResult plan(const Scenario& scenario, const PlanOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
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
  r.lower_bound_s = bd.lower_bound_s;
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
    r.elapsed_s = elapsed();
    return r;
  }
  if (options.on_progress) options.on_progress({elapsed(), INFINITY, r.lower_bound_s});
  engine::SearchOptions so;
  so.seed = options.seed;
  so.time_limit_s = options.time_limit_s;
  if (const char* e = std::getenv("CAFES_PLAN_EFFORT")) so.effort = std::clamp(std::atof(e), 0.01, 100.0);
  if (options.on_progress)
    so.on_improve = [&](double best) { options.on_progress({elapsed(), best, r.lower_bound_s}); };
  engine::SearchResult sr = engine::search(p, r.lower_bound_s, so);
  r.evaluations = sr.evaluations;
  if (!sr.found) {
    r.status = PlanStatus::timeout;
    r.reason = "no conflict-free schedule found within the search budget";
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
  r.lower_bound_s = std::min(r.lower_bound_s, r.makespan_s);
  r.status = r.makespan_s <= r.lower_bound_s * (1 + 1e-9) ? PlanStatus::optimal : PlanStatus::feasible;
  r.elapsed_s = elapsed();
  return r;
}

}  // namespace cafes
