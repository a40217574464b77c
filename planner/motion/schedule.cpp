// The schedule document (`cafes.schedule/1`): building it from a plan, writing and
// reading it.
#include "cafes/planner/motion/schedule.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/core/version.hpp"

namespace cafes {

namespace {

const char* status_name(PlanStatus s) {
  switch (s) {
    case PlanStatus::optimal: return "optimal";
    case PlanStatus::feasible: return "feasible";
    case PlanStatus::infeasible: return "infeasible";
    case PlanStatus::timeout: return "timeout";
  }
  return "?";
}

}  // namespace

std::vector<double> static_sag_at(const Scenario& scenario, const std::vector<double>& positions_m,
                                  const std::vector<double>& payload_kg) {
  CAFES_REQUIRE(positions_m.size() == scenario.cafes.size() && payload_kg.size() == scenario.cafes.size(),
                "positions " << positions_m.size() << ", payloads " << payload_kg.size() << ", CAFEs "
                             << scenario.cafes.size());
  std::vector<PointLoad> loads;
  std::vector<int> load_of(positions_m.size(), -1);
  for (std::size_t c = 0; c < positions_m.size(); ++c) {
    // a CAFE at an anchor does not load the cable (sag 0 there)
    if (positions_m[c] > 0 && positions_m[c] < scenario.rig.span_m) {
      load_of[c] = static_cast<int>(loads.size());
      loads.push_back({positions_m[c], scenario.cafes[c].mass_kg + payload_kg[c]});
    }
  }
  std::vector<double> out(positions_m.size(), 0.0);
  if (loads.empty()) return out;
  const SagResult r = solve_sag(scenario.rig, loads);
  for (std::size_t c = 0; c < positions_m.size(); ++c) {
    if (load_of[c] >= 0) out[c] = r.sag_m[load_of[c]];
  }
  return out;
}

std::vector<PayloadHold> payload_holds(const Scenario& sc, const Schedule& s) {
  // per task with a payload: each member's first start and last end
  std::map<int, std::map<int, std::pair<double, double>>> span;  // task -> cafe -> [start, end]
  for (const CafeSchedule& cs : s.cafes) {
    const int c = sc.cafe_index(cs.id);
    if (c < 0) continue;
    for (const ScheduledTask& e : cs.tasks) {
      const int ti = sc.task_index(e.task);
      if (ti < 0 || !(sc.tasks[ti].payload_kg > 0)) continue;
      auto [it, fresh] = span[ti].emplace(c, std::pair{e.start_s, e.end_s});
      if (!fresh) it->second = {std::min(it->second.first, e.start_s), std::max(it->second.second, e.end_s)};
    }
  }
  std::vector<PayloadHold> out;
  for (const auto& [ti, members] : span) {
    const double share = sc.tasks[ti].payload_kg / static_cast<double>(members.size());
    for (const auto& [c, ab] : members) out.push_back({c, ti, ab.first, ab.second, share});
  }
  return out;
}

std::vector<double> payloads_at(const std::vector<PayloadHold>& holds, std::size_t cafes, double t_s) {
  std::vector<double> kg(cafes, 0.0);
  for (const PayloadHold& h : holds) {
    if (h.start_s <= t_s && t_s < h.end_s && static_cast<std::size_t>(h.cafe) < cafes) kg[h.cafe] += h.mass_kg;
  }
  return kg;
}

Schedule build_schedule(const Scenario& sc, const PlanResult& plan) {
  const std::size_t n = sc.cafes.size();
  CAFES_REQUIRE(plan.commands.size() == n, "plan has commands for " << plan.commands.size() << " CAFEs, scenario "
                                                                    << n);
  CAFES_REQUIRE(plan.tasks.size() == sc.tasks.size(),
                "plan has " << plan.tasks.size() << " task timings, scenario " << sc.tasks.size() << " tasks");
  Schedule s;
  s.scenario = sc.name;
  s.status = status_name(plan.status);
  s.makespan_s = plan.makespan_s;
  s.lower_bound_s = plan.lower_bound_s;
  s.speed_mps = sc.rig.drive.speed_mps;
  s.switch_time_s = sc.rig.clamp.switch_time_s;
  s.engage_delay_s = sc.rig.clamp.engage_delay_s;
  const ClampTiming timing{s.speed_mps, s.switch_time_s, s.engage_delay_s};
  for (std::size_t c = 0; c < n; ++c) {
    CafeSchedule cs;
    cs.id = sc.cafes[c].id;
    cs.commands = plan.commands[c];
    cs.trajectory = trajectory_from_commands(sc.cafes[c].position_m, cs.commands, timing, plan.makespan_s);
    s.cafes.push_back(std::move(cs));
  }

  // task entries, each with the position its CAFE is at then
  struct Pending {
    int cafe;
    int task;
    ScheduledTask entry;
  };
  std::vector<Pending> pending;
  for (std::size_t ti = 0; ti < sc.tasks.size(); ++ti) {
    const TaskSpec& ts = sc.tasks[ti];
    const TaskTiming& tt = plan.tasks[ti];
    for (int c : tt.cafes) {
      CAFES_REQUIRE(c >= 0 && static_cast<std::size_t>(c) < n, "task " << ts.id << " member " << c);
      const auto& traj = s.cafes[c].trajectory;
      auto entry = [&](const std::string& phase, double a, double b, bool track_end) {
        ScheduledTask e;
        e.task = ts.id;
        e.phase = phase;
        e.start_s = a;
        e.end_s = b;
        e.position_m = position_at(traj, a);
        e.end_position_m = track_end ? position_at(traj, b) : e.position_m;
        pending.push_back({c, static_cast<int>(ti), e});
      };
      switch (ts.kind) {
        case TaskKind::visit: entry("", tt.start_s, tt.end_s, false); break;
        case TaskKind::carry:
          entry("pick", tt.start_s, tt.pick_end_s, false);
          entry("place", tt.place_start_s, tt.end_s, false);
          break;
        case TaskKind::mirror: entry("", tt.start_s, tt.end_s, true); break;
      }
    }
  }

  std::stable_sort(pending.begin(), pending.end(), [](const Pending& a, const Pending& b) {
    if (a.entry.start_s != b.entry.start_s) return a.entry.start_s < b.entry.start_s;
    return a.task < b.task;
  });
  for (Pending& p : pending) s.cafes[p.cafe].tasks.push_back(std::move(p.entry));

  // sag at each entry's start: every CAFE where it is then, with the payloads it holds then
  const std::vector<PayloadHold> holds = payload_holds(sc, s);
  std::map<double, std::vector<double>> sag_cache;
  auto sag_at = [&](double t) -> const std::vector<double>& {
    auto it = sag_cache.find(t);
    if (it != sag_cache.end()) return it->second;
    std::vector<double> pos(n);
    for (std::size_t c = 0; c < n; ++c) pos[c] = position_at(s.cafes[c].trajectory, t);
    return sag_cache.emplace(t, static_sag_at(sc, pos, payloads_at(holds, n, t))).first->second;
  };
  for (std::size_t c = 0; c < n; ++c) {
    for (ScheduledTask& e : s.cafes[c].tasks) e.sag_m = sag_at(e.start_s)[c];
  }
  return s;
}

namespace {

nlohmann::json num_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

}  // namespace

nlohmann::json schedule_to_json(const Schedule& s) {
  using nlohmann::json;
  json doc = {{"format", "cafes.schedule/1"},
              {"generator", generator()},
              {"scenario", s.scenario},
              {"status", s.status},
              {"makespan_s", s.makespan_s},
              {"lower_bound_s", s.lower_bound_s},
              {"drive", {{"speed_mps", s.speed_mps}}},
              {"clamp", {{"switch_time_s", s.switch_time_s}, {"engage_delay_s", s.engage_delay_s}}}};
  if (!s.stopped.empty()) doc["stopped"] = s.stopped;
  json cafes = json::array();
  struct Event {
    double t;
    std::size_t cafe, k;
  };
  std::vector<Event> events;
  for (std::size_t c = 0; c < s.cafes.size(); ++c) {
    const CafeSchedule& cs = s.cafes[c];
    json commands = json::array(), trajectory = json::array(), tasks = json::array();
    for (std::size_t k = 0; k < cs.commands.size(); ++k) {
      commands.push_back({{"t_s", cs.commands[k].t_s}, {"clamp", to_string(cs.commands[k].clamp)}});
      events.push_back({cs.commands[k].t_s, c, k});
    }
    for (const Knot& k : cs.trajectory) trajectory.push_back({{"t_s", k.t_s}, {"position_m", k.position_m}});
    for (const ScheduledTask& e : cs.tasks) {
      json j = {{"task", e.task}};
      if (!e.phase.empty()) j["phase"] = e.phase;
      j["start_s"] = e.start_s;
      j["end_s"] = e.end_s;
      j["position_m"] = e.position_m;
      if (e.end_position_m != e.position_m) j["end_position_m"] = e.end_position_m;
      j["sag_m"] = num_or_null(e.sag_m);
      tasks.push_back(std::move(j));
    }
    cafes.push_back({{"id", cs.id}, {"commands", commands}, {"trajectory", trajectory}, {"tasks", tasks}});
  }
  doc["cafes"] = std::move(cafes);
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    if (a.t != b.t) return a.t < b.t;
    return a.cafe < b.cafe;
  });
  json ev = json::array();
  for (const Event& e : events) {
    ev.push_back({{"t_s", e.t}, {"cafe", s.cafes[e.cafe].id}, {"clamp", to_string(s.cafes[e.cafe].commands[e.k].clamp)}});
  }
  doc["events"] = std::move(ev);
  return doc;
}

Schedule schedule_from_json(const JsonView& v) {
  v.expect_format("cafes.schedule/1");
  Schedule s;
  s.source = v.source();
  s.scenario = v.string_or("scenario", "");
  v.string_or("generator", "");  // who wrote it: any program may
  s.status = v.string_or("status", "");
  s.stopped = v.string_or("stopped", "");
  s.makespan_s = v.non_negative("makespan_s");
  s.lower_bound_s = v.non_negative_or("lower_bound_s", 0.0);
  if (const auto d = v.find("drive")) s.speed_mps = d->positive_or("speed_mps", 0.0);
  if (const auto c = v.find("clamp")) {
    s.switch_time_s = c->non_negative_or("switch_time_s", 0.0);
    s.engage_delay_s = c->non_negative_or("engage_delay_s", 0.0);
  }
  const JsonView cafes = v.at("cafes");
  for (const JsonView& c : cafes.items()) {
    c.expect_object();
    CafeSchedule cs;
    cs.id = c.at("id").nonempty_string();
    if (const auto cmds = c.find("commands")) {
      for (const JsonView& k : cmds->items()) {
        k.expect_object();
        const double t = k.number("t_s");
        const JsonView cl = k.at("clamp");
        const auto state = clamp_state_from_string(cl.string());
        if (!state) cl.fail("expected \"lower\", \"stationary\" or \"upper\", got " + describe(cl.json()));
        cs.commands.push_back({t, *state});
      }
    }
    const JsonView traj = c.at("trajectory");
    for (const JsonView& k : traj.items()) {
      k.expect_object();
      cs.trajectory.push_back({k.number("t_s"), k.number("position_m")});
    }
    if (const auto tasks = c.find("tasks")) {
      for (const JsonView& e : tasks->items()) {
        e.expect_object();
        ScheduledTask st;
        st.task = e.at("task").nonempty_string();
        st.phase = e.string_or("phase", "");
        if (!st.phase.empty() && st.phase != "pick" && st.phase != "place") {
          e.at("phase").fail("expected \"pick\" or \"place\", got " + describe(e.at("phase").json()));
        }
        st.start_s = e.number("start_s");
        st.end_s = e.number("end_s");
        st.position_m = e.number("position_m");
        st.end_position_m = e.number_or("end_position_m", st.position_m);
        st.sag_m = e.find("sag_m") ? e.at("sag_m").number() : std::numeric_limits<double>::quiet_NaN();
        cs.tasks.push_back(std::move(st));
      }
    }
    s.cafes.push_back(std::move(cs));
  }
  return s;
}

Schedule load_schedule_file(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  return schedule_from_json(JsonView(doc, path));
}

}  // namespace cafes
