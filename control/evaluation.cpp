#include "cafes/control/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"

namespace cafes::control {

namespace {

struct Track {
  std::vector<double> t, x;
  double at(double time) const {
    const auto it = std::lower_bound(t.begin(), t.end(), time);
    if (it == t.begin()) return x.front();
    if (it == t.end()) return x.back();
    const std::size_t k = static_cast<std::size_t>(it - t.begin());
    const double w = (time - t[k - 1]) / (t[k] - t[k - 1]);
    return x[k - 1] + w * (x[k] - x[k - 1]);
  }
};

}  // namespace

std::vector<nlohmann::json> read_json_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot read the file");
  std::vector<nlohmann::json> out;
  std::string line;
  for (long long n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path + ": line " + std::to_string(n), std::string("not JSON: ") + e.what());
    }
  }
  return out;
}

RunEvaluation evaluate_run(const Scenario& sc, const std::vector<nlohmann::json>& twin_log,
                           const std::vector<nlohmann::json>& exec_log) {
  RunEvaluation ev;
  ev.tasks = static_cast<int>(sc.tasks.size());
  const std::size_t n = sc.cafes.size();
  std::vector<Track> tracks(n);
  std::map<double, std::vector<double>> by_time;  // t → x per CAFE (NaN until seen)
  for (const nlohmann::json& j : twin_log) {
    const int i = sc.cafe_index(j.at("cafe").get<std::string>());
    if (i < 0) continue;
    const double t = j.at("t_s").get<double>(), x = j.at("x_m").get<double>();
    tracks[i].t.push_back(t);
    tracks[i].x.push_back(x);
    auto& row = by_time[t];
    if (row.empty()) row.assign(n, std::numeric_limits<double>::quiet_NaN());
    row[i] = x;
  }
  ev.min_clearance_m = std::numeric_limits<double>::infinity();
  for (const auto& [t, row] : by_time) {
    for (std::size_t i = 0; i + 1 < n; ++i) {
      if (std::isnan(row[i]) || std::isnan(row[i + 1])) continue;
      const double c = row[i + 1] - row[i] - 0.5 * (sc.cafes[i].length_m + sc.cafes[i + 1].length_m);
      if (c < ev.min_clearance_m) {
        ev.min_clearance_m = c;
        ev.min_clearance_at = sc.cafes[i].id + "|" + sc.cafes[i + 1].id + " at " + std::to_string(t) + " s";
      }
    }
  }
  // task events per task and kind
  struct Ev {
    double t;
    int cafe;
  };
  std::map<std::pair<std::string, bool>, std::vector<Ev>> events;
  std::map<std::string, std::vector<int>> ended;
  double last_t = -1;
  std::pair<std::string, bool> last_key;
  for (const nlohmann::json& j : exec_log) {
    const std::string type = j.at("type").get<std::string>();
    if (type == "replan") ++ev.replans;
    if (type != "task") continue;
    const int i = sc.cafe_index(j.at("cafe").get<std::string>());
    const std::string task = j.at("task").get<std::string>();
    const bool start = j.at("event").get<std::string>() == "start";
    const double t = j.at("t_s").get<double>();
    // a re-planned task starts again: keep its last attempt
    auto& list = events[{task, start}];
    if (start && !list.empty() && t - list.back().t > 1e-9 && ended[task].empty()) list.clear();
    list.push_back({t, i});
    if (!start) ended[task].push_back(i);
    if (t >= last_t) last_t = t, last_key = {task, start};
    ++ev.task_events;
  }
  for (const TaskSpec& task : sc.tasks) {
    const auto e = ended.find(task.id);
    if (e != ended.end() && static_cast<int>(e->second.size()) >= task.crew) ++ev.tasks_done;
  }
  double sum = 0;
  int count = 0;
  for (const auto& [key, list] : events) {
    const int t = sc.task_index(key.first);
    if (t < 0 || list.empty()) continue;
    const TaskSpec& task = sc.tasks[t];
    const bool start = key.second;
    std::vector<std::pair<double, double>> members;  // (true x, event t)
    for (const Ev& e : list) {
      if (e.cafe >= 0 && !tracks[e.cafe].t.empty()) members.emplace_back(tracks[e.cafe].at(e.t), e.t);
    }
    std::sort(members.begin(), members.end());
    const int k = static_cast<int>(members.size());
    std::vector<double> place(k);
    for (int m = 0; m < k; ++m) {
      if (task.kind == TaskKind::mirror) {
        const double sep = start ? task.from_separation_m : task.to_separation_m;
        place[m] = task.position_m + (m == 0 ? -0.5 : 0.5) * sep;
      } else {
        const double centre = task.kind == TaskKind::carry && !start ? task.to_m : task.position_m;
        place[m] = centre + Scenario::member_offset_m(m, k, task.separation_m);
      }
      const double err = std::abs(members[m].first - place[m]);
      ev.worst_task_error_m = std::max(ev.worst_task_error_m, err);
      sum += err, ++count;
      if (key == last_key) ev.final_task_error_m = std::max(ev.final_task_error_m, err);
      if (m > 0) {
        const double rel = std::abs((members[m].first - members[m - 1].first) - (place[m] - place[m - 1]));
        ev.worst_pair_error_m = std::max(ev.worst_pair_error_m, rel);
      }
    }
  }
  ev.mean_task_error_m = count > 0 ? sum / count : 0;
  return ev;
}

}  // namespace cafes::control
