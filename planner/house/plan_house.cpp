#include "cafes/planner/house/plan_house.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>

#include "cafes/core/parallel.hpp"
#include "cafes/planner/house/limits.hpp"

namespace cafes {

std::string HouseLine::status() const {
  if (result.schedule && !result.violations.empty()) return "rejected";
  return to_string(result.plan.status);
}

double HouseLine::utilisation() const {
  if (!result.verified() || result.schedule->makespan_s <= 0) return 0;
  return work_s / (cafes * result.schedule->makespan_s);
}

bool HousePlan::complete() const {
  if (!assignment.unassigned.empty()) return false;
  return std::all_of(lines.begin(), lines.end(), [](const HouseLine& l) { return l.result.verified(); });
}

HousePlan plan_house(const HouseTasks& house, const HousePlanOptions& options) {
  const Greenhouse& g = house.greenhouse;
  HousePlan hp;
  hp.assignment = assign_tasks(line_reaches(house), house.tasks);
  const double time_limit_s = options.time_limit_s.value_or(house.options.time_limit_s);
  hp.time_limit_s = time_limit_s;
  hp.effort = options.effort.value_or(house.options.effort);
  for (std::size_t li = 0; li < house.design.lines.size(); ++li) {
    const LineDesign& d = house.design.lines[li];
    HouseLine line;
    line.index = li;
    line.y_m = d.y_m;
    line.cafes = d.cafes;
    line.tasks = hp.assignment.tasks[li];
    line.work_s = hp.assignment.work_s[li];
    house_limits::check(static_cast<double>(line.tasks.size()), house_limits::max_tasks_per_line, "tasks_per_line",
                        "tasks", house.source + ": line " + std::to_string(li) + " (the tasks within its reach)");
    std::vector<LineTask> tasks;
    for (int t : line.tasks) {
      const HouseTask& ht = house.tasks[t];
      tasks.push_back({ht.id, hp.assignment.centre_m[t], ht.duration_s, ht.crew, ht.separation_m, ht.payload_kg,
                       ht.release_s, ht.due_s});
    }
    const std::string name = (house.name.empty() ? g.name : house.name) + " line " + std::to_string(li);
    line.scenario = line_scenario_json(g, {name, d.pretension_N, d.supports_m, d.cafes}, tasks, time_limit_s,
                                       house.options.seed);
    hp.lines.push_back(std::move(line));
  }
  // The busiest lines first, so the last to finish are short ones.
  std::vector<std::size_t> order(hp.lines.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return hp.lines[a].work_s > hp.lines[b].work_s; });
  PlanOptions po;
  po.time_limit_s = time_limit_s;
  po.seed = house.options.seed;
  po.effort = hp.effort;
  po.terminate = options.terminate;
  parallel_for(order.size(), options.jobs, [&](std::size_t k) {
    HouseLine& line = hp.lines[order[k]];
    const auto t0 = std::chrono::steady_clock::now();
    line.result = plan_line(line.scenario, po);
    line.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  for (const HouseLine& l : hp.lines) {
    if (l.result.verified()) hp.makespan_s = std::max(hp.makespan_s, l.result.schedule->makespan_s);
  }
  return hp;
}

}  // namespace cafes
