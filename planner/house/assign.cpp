#include "cafes/planner/house/assign.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "cafes/core/format.hpp"
#include "cafes/planner/motion/scenario.hpp"

namespace cafes {

namespace {

constexpr double kTol = 1e-9;  // m

/// Half the length of a crew, centre to outer member, m.
double half_crew_m(const HouseTask& t) { return 0.5 * (t.crew - 1) * t.separation_m; }

}  // namespace

std::vector<LineReach> line_reaches(const HouseTasks& house) {
  const Greenhouse& g = house.greenhouse;
  std::vector<LineReach> out;
  for (const LineDesign& l : house.design.lines) {
    out.push_back({l.y_m, l.cafes, g.cafe.length_m / 2, g.length_m - g.cafe.length_m / 2, g.cafe.reach_m});
  }
  return out;
}

double needed_reach_m(const LineReach& line, const HouseTask& t) {
  const double half = half_crew_m(t);
  if (line.hi_m - line.lo_m < 2 * half - kTol) return std::numeric_limits<double>::infinity();
  const double c = std::clamp(t.x_m, line.lo_m + half, std::max(line.lo_m + half, line.hi_m - half));
  double worst = 0;
  for (int i = 0; i < t.crew; ++i) {
    const double x = c + Scenario::member_offset_m(i, t.crew, t.separation_m);
    worst = std::max(worst, std::hypot(x - t.x_m, t.y_m - line.y_m));
  }
  return worst;
}

std::optional<double> crew_centre_m(const LineReach& line, const HouseTask& t) {
  if (t.crew > line.cafes || needed_reach_m(line, t) > line.reach_m + kTol) return std::nullopt;
  const double half = half_crew_m(t);
  return std::clamp(t.x_m, line.lo_m + half, line.hi_m - half);
}

Assignment assign_tasks(const std::vector<LineReach>& lines, const std::vector<HouseTask>& tasks) {
  Assignment a;
  a.line.assign(tasks.size(), -1);
  a.centre_m.assign(tasks.size(), 0.0);
  a.tasks.assign(lines.size(), {});
  a.work_s.assign(lines.size(), 0.0);
  std::vector<std::vector<int>> candidates(tasks.size());
  auto work = [&](int t) { return tasks[t].duration_s * tasks[t].crew; };
  auto give = [&](int t, int l) {
    a.line[t] = l;
    a.centre_m[t] = *crew_centre_m(lines[l], tasks[t]);
    a.work_s[l] += work(t);
  };
  std::vector<int> shared;
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    for (std::size_t l = 0; l < lines.size(); ++l) {
      if (crew_centre_m(lines[l], tasks[t])) candidates[t].push_back(static_cast<int>(l));
    }
    if (candidates[t].size() == 1) give(static_cast<int>(t), candidates[t].front());
    if (candidates[t].size() > 1) shared.push_back(static_cast<int>(t));
  }
  // Shared tasks, largest first (ties: input order), to the line with the least work per CAFE.
  std::stable_sort(shared.begin(), shared.end(), [&](int p, int q) { return work(p) > work(q); });
  for (int t : shared) {
    int best = -1;
    double best_load = 0;
    for (int l : candidates[t]) {
      const double load = (a.work_s[l] + work(t)) / lines[l].cafes;
      if (best < 0 || load < best_load) best = l, best_load = load;
    }
    give(t, best);
  }
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    if (a.line[t] >= 0) {
      a.tasks[a.line[t]].push_back(static_cast<int>(t));
      continue;
    }
    const HouseTask& task = tasks[t];
    int most = 0;
    for (const LineReach& l : lines) most = std::max(most, l.cafes);
    std::string why;
    if (task.crew > most) {
      why = "needs a crew of " + std::to_string(task.crew) + " CAFEs, but no line has more than " + std::to_string(most);
    } else {
      int nearest = -1;
      double need = std::numeric_limits<double>::infinity();
      for (std::size_t l = 0; l < lines.size(); ++l) {
        if (lines[l].cafes < task.crew) continue;
        const double r = needed_reach_m(lines[l], task);
        if (nearest < 0 || r < need) nearest = static_cast<int>(l), need = r;
      }
      if (!std::isfinite(need)) {
        why = "the crew of " + std::to_string(task.crew) + " at " + fmt(task.separation_m) + " m spans " +
              fmt(2 * half_crew_m(task)) + " m, more than the travel range of " +
              fmt(lines.front().hi_m - lines.front().lo_m) + " m";
      } else {
        why = "out of reach: the nearest line able to do it, line " + std::to_string(nearest) + " at y = " +
              fmt(lines[nearest].y_m) + " m, would need an arm reach of " + fmt(need) + " m (reach " +
              fmt(lines[nearest].reach_m) + " m)";
      }
    }
    a.unassigned.push_back({static_cast<int>(t), why});
  }
  return a;
}

}  // namespace cafes
