#include "cafes/planner/design/throughput.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cafes/core/splitmix64.hpp"

namespace cafes {

std::uint64_t day_seed(std::uint64_t seed, std::size_t line) {
  SplitMix64 g{seed};
  std::uint64_t s = g.next();
  for (std::size_t i = 0; i < line; ++i) s = g.next();
  return s;
}

std::vector<LineTask> representative_day(const Greenhouse& g, const std::vector<PlanRegion>& served,
                                         double tasks_per_day, std::uint64_t seed) {
  const auto n = static_cast<std::size_t>(std::llround(tasks_per_day));
  std::vector<LineTask> day;
  if (n == 0) return day;
  const std::vector<PlanTriangle> tri = triangulate(served);
  std::vector<double> cumulative;
  double total = 0;
  for (const PlanTriangle& t : tri) {
    const auto& [a, b, c] = t;
    total += std::abs((b.first - a.first) * (c.second - a.second) - (c.first - a.first) * (b.second - a.second)) / 2;
    cumulative.push_back(total);
  }
  if (!(total > 0)) return day;  // no area: nothing to do
  const double lo = g.cafe.length_m / 2, hi = g.length_m - g.cafe.length_m / 2;
  SplitMix64 rng{seed};
  day.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double u = rng.uniform(0, total);
    const std::size_t i = std::min<std::size_t>(
        tri.size() - 1, static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) -
                                                 cumulative.begin()));
    double r1 = rng.uniform(0, 1), r2 = rng.uniform(0, 1);
    if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
    const auto& [a, b, c] = tri[i];
    const double x = a.first + r1 * (b.first - a.first) + r2 * (c.first - a.first);
    LineTask t;
    t.id = "d" + std::to_string(k + 1);
    t.x_m = std::clamp(x, lo, hi);
    t.duration_s = g.work.task_duration_s;
    t.payload_kg = g.cafe.payload_kg;
    day.push_back(std::move(t));
  }
  return day;
}

PlanOptions day_plan_options(std::uint64_t seed) {
  PlanOptions o;
  o.effort = 1;
  o.time_limit_s = 30;
  o.seed = seed;
  return o;
}

DayPlan plan_day(const Greenhouse& g, const LineSetup& line, const std::vector<LineTask>& day, std::uint64_t seed,
                 const PlanOptions& options) {
  DayPlan d;
  d.tasks = static_cast<int>(day.size());
  d.seed = seed;
  const LinePlan lp = plan_line(line_scenario_json(g, line, day, options.time_limit_s, options.seed), options);
  d.status = to_string(lp.plan.status);
  d.evaluations = lp.plan.evaluations;
  d.lower_bound_s = lp.plan.lower_bound_s;
  if (!lp.schedule) {
    d.reason = lp.plan.reason;
    d.makespan_s = std::numeric_limits<double>::infinity();
    return d;
  }
  if (!lp.verified()) {
    throw std::logic_error(line.name + ": the planner's schedule of the representative day fails the verifier (" +
                           lp.violations.front().rule + ": " + lp.violations.front().message + ")");
  }
  d.makespan_s = lp.schedule->makespan_s;
  return d;
}

}  // namespace cafes
