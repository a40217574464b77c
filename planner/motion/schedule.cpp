// The schedule document (`cafes.schedule/2`): building it from a plan (on the 1 µs /
// 1 µm grid), writing and reading it.
#include "cafes/planner/motion/schedule.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <tuple>
#include <unordered_map>
#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/core/parallel.hpp"
#include "cafes/core/utc_time.hpp"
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

/// Times are written on a 1 µs grid, positions (and sags) on a 1 µm grid.
double to_micro(double x) { return std::nearbyint(x * 1e6) / 1e6 + 0.0; }  // + 0.0: never -0

/// Puts the plan's times on the 1 µs grid without letting the CAFEs' positions drift.
///
/// A command's effect moving by δ moves everything the CAFE does afterwards by
/// v·(s_before − s_after)·δ (s = −1, 0, +1 the strand's direction), so rounding every
/// command to the nearest µs would let these errors add up over the moves. Here each
/// command instant (all commands at the same instant together, so crews and hand-overs
/// stay simultaneous) goes to the nearest grid point unless that would put a CAFE more
/// than half a µs of travel off its planned positions; then it goes the other way, but
/// never so that the time between two commands of a CAFE (a dwell, a switch) shrinks by
/// a µs. Any other time — a task's start or end, the makespan — that is the effect of a
/// command moves with that command; the rest go to the nearest grid point or, with
/// `fix`, as the caller says, and the same instant always goes the same way.
class TimeGrid {
 public:
  TimeGrid(const std::vector<std::vector<ClampCommand>>& commands, double engage_delay_s) {
    struct Cmd {
      double t;
      std::size_t cafe;
      int weight;  // direction before − direction after
    };
    std::vector<Cmd> cmds;
    for (std::size_t c = 0; c < commands.size(); ++c) {
      int dir = 0;
      for (const ClampCommand& k : commands[c]) {
        cmds.push_back({k.t_s, c, dir - direction(k.clamp)});
        dir = direction(k.clamp);
      }
    }
    std::stable_sort(cmds.begin(), cmds.end(), [](const Cmd& a, const Cmd& b) { return a.t < b.t; });
    const std::size_t n = commands.size();
    std::vector<double> drift(n, 0.0);  // s of travel: position error / v
    std::vector<double> last_shift(n, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t i = 0, j = 0; i < cmds.size(); i = j) {
      const double t = cmds[i].t;
      for (j = i; j < cmds.size() && cmds[j].t - t < kSame; ++j) {
      }
      const double down = std::floor(t * 1e6) / 1e6 - t, up = down + 1e-6;
      auto worst = [&](double shift) {
        double w = 0;
        for (std::size_t k = i; k < j; ++k) w = std::max(w, std::abs(drift[cmds[k].cafe] + cmds[k].weight * shift));
        return w;
      };
      auto keeps_gaps = [&](double shift) {
        for (std::size_t k = i; k < j; ++k) {
          if (shift - last_shift[cmds[k].cafe] < -0.95e-6) return false;
        }
        return true;
      };
      const bool nearest_up = up < -down;
      const double wn = worst(nearest_up ? up : down), wo = worst(nearest_up ? down : up);
      bool go_up = (wn > 0.5e-6 && wo < wn) ? !nearest_up : nearest_up;
      // a gap shrinks least upwards: by less than a µs when no way keeps it (the CAFE's last
      // command went up by almost a µs, this one is just below a grid point)
      if (!keeps_gaps(go_up ? up : down)) go_up = true;
      const double shift = go_up ? up : down;
      for (std::size_t k = i; k < j; ++k) {
        drift[cmds[k].cafe] += cmds[k].weight * shift;
        last_shift[cmds[k].cafe] = shift;
      }
      decided_.emplace_back(t, shift);
      decided_.emplace_back(t + engage_delay_s, shift);
    }
    std::sort(decided_.begin(), decided_.end());
  }

  /// How far `t` moves to the grid, if that is decided.
  std::optional<double> shift(double t) const {
    // the first decided instant from t − kSame on, among the commands' and the fixed ones
    const auto it = std::lower_bound(decided_.begin(), decided_.end(), std::make_pair(t - kSame, -1.0));
    const auto more = fixed_.lower_bound(t - kSame);
    const bool in_decided = it != decided_.end() && it->first < t + kSame;
    const bool in_fixed = more != fixed_.end() && more->first < t + kSame;
    if (in_decided && (!in_fixed || it->first <= more->first)) return it->second;
    if (in_fixed) return more->second;
    return std::nullopt;
  }
  /// `t` on the grid.
  double operator()(double t) const { return to_micro(t + shift(t).value_or(0.0)); }
  /// Decides that `t` moves by about `by` (unless it is decided) and returns it on the grid.
  double fix(double t, double by) {
    if (!shift(t)) fixed_.emplace(t, to_micro(t + by) - t);
    return (*this)(t);
  }

 private:
  static constexpr double kSame = 1e-9;  ///< s: times closer than this are the same instant
  std::vector<std::pair<double, double>> decided_;  ///< (instant, its shift) of the commands, sorted
  std::map<double, double> fixed_;                  ///< instant → its shift, for the others (fix())
};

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

double static_sag_of(const Scenario& scenario, const std::vector<double>& positions_m,
                     const std::vector<double>& payload_kg, int cafe) {
  CAFES_REQUIRE(positions_m.size() == scenario.cafes.size() && payload_kg.size() == scenario.cafes.size() &&
                    cafe >= 0 && static_cast<std::size_t>(cafe) < positions_m.size(),
                "positions " << positions_m.size() << ", payloads " << payload_kg.size() << ", CAFEs "
                             << scenario.cafes.size() << ", CAFE " << cafe);
  const Rig& rig = scenario.rig;
  const double x = positions_m[cafe];
  const double tol = std::max(1e-6, 1e-9 * rig.span_m);  // the sag models' node merging distance
  double lo = 0, hi = rig.span_m;
  for (double s : rig.supports_m) {
    if (s <= x) lo = std::max(lo, s);
    if (s >= x) hi = std::min(hi, s);
  }
  if (x - lo <= tol || hi - x <= tol) return 0.0;  // on a support or an anchor
  Rig span = rig;
  span.span_m = hi - lo;
  span.supports_m.clear();
  std::vector<PointLoad> loads;
  int mine = -1;
  for (std::size_t c = 0; c < positions_m.size(); ++c) {
    const double u = positions_m[c];
    if (u - lo <= tol || hi - u <= tol) continue;  // outside the span, or carried by its ends
    if (static_cast<int>(c) == cafe) mine = static_cast<int>(loads.size());
    loads.push_back({u - lo, scenario.cafes[c].mass_kg + payload_kg[c]});
  }
  return solve_sag(span, loads).sag_m[mine];
}

std::vector<PayloadHold> payload_holds(const Scenario& sc, const Schedule& s) {
  // per task with a payload: each member's first start and last end
  std::map<int, std::map<int, std::pair<double, double>>> span;  // task -> cafe -> [start, end]
  std::unordered_map<std::string, int> task_of;                   // the payload tasks by id
  for (std::size_t ti = 0; ti < sc.tasks.size(); ++ti)
    if (sc.tasks[ti].payload_kg > 0) task_of.emplace(sc.tasks[ti].id, static_cast<int>(ti));
  for (const CafeSchedule& cs : s.cafes) {
    const int c = sc.cafe_index(cs.id);
    if (c < 0) continue;
    for (const ScheduledTask& e : cs.tasks) {
      const auto found = task_of.find(e.task);
      if (found == task_of.end()) continue;
      const int ti = found->second;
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
  TimeGrid grid(plan.commands, sc.rig.clamp.engage_delay_s);
  Schedule s;
  s.scenario = sc.name;
  s.status = status_name(plan.status);
  s.speed_mps = sc.rig.drive.speed_mps;
  s.switch_time_s = sc.rig.clamp.switch_time_s;
  s.engage_delay_s = sc.rig.clamp.engage_delay_s;
  for (std::size_t c = 0; c < n; ++c) {
    CafeSchedule cs;
    cs.id = sc.cafes[c].id;
    cs.commands = plan.commands[c];
    for (ClampCommand& k : cs.commands) k.t_s = grid(k.t_s);
    s.cafes.push_back(std::move(cs));
  }

  // task entries on the grid: a dwell keeps its length (an end that is no command's effect
  // moves with the start), and the makespan is the last end as written
  struct Pending {
    int cafe;
    int task;
    ScheduledTask entry;
    bool track_end;  // mirror: the position at the end too
  };
  std::vector<Pending> pending;
  for (std::size_t ti = 0; ti < sc.tasks.size(); ++ti) {
    const TaskSpec& ts = sc.tasks[ti];
    const TaskTiming& tt = plan.tasks[ti];
    for (int c : tt.cafes) {
      CAFES_REQUIRE(c >= 0 && static_cast<std::size_t>(c) < n, "task " << ts.id << " member " << c);
      auto entry = [&](const std::string& phase, double a, double b, bool track_end) {
        ScheduledTask e;
        e.task = ts.id;
        e.phase = phase;
        e.start_s = a;  // put on the grid below, in time order
        e.end_s = b;
        pending.push_back({c, static_cast<int>(ti), e, track_end});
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
  // In time order, so that of back-to-back entries (no command between them) the later
  // starts where the earlier ends: a chain of dwells moves with its first start, and only
  // its last dwell, ending at a command's effect, changes (by less than a µs). A start that
  // is no command's effect and follows no entry moves with its end.
  std::vector<std::size_t> by_start(pending.size());
  for (std::size_t i = 0; i < by_start.size(); ++i) by_start[i] = i;
  std::stable_sort(by_start.begin(), by_start.end(),
                   [&](std::size_t x, std::size_t y) { return pending[x].entry.start_s < pending[y].entry.start_s; });
  for (std::size_t i : by_start) {
    ScheduledTask& e = pending[i].entry;
    const double a = e.start_s, b = e.end_s;
    e.start_s = grid.fix(a, grid.shift(b).value_or(0.0));
    e.end_s = grid.fix(b, e.start_s - a);
  }
  s.makespan_s = pending.empty() ? grid(plan.makespan_s) : 0.0;
  for (const Pending& p : pending) s.makespan_s = std::max(s.makespan_s, p.entry.end_s);
  s.lower_bound_s = std::min(grid(plan.lower_bound_s), s.makespan_s);

  // the motion the commands on the grid produce (exact), and its knots as written (rounded);
  // each entry at the position its CAFE is at then
  const ClampTiming timing{s.speed_mps, s.switch_time_s, s.engage_delay_s};
  std::vector<std::vector<Knot>> motion(n);
  for (std::size_t c = 0; c < n; ++c) {
    motion[c] = trajectory_from_commands(sc.cafes[c].position_m, s.cafes[c].commands, timing, s.makespan_s);
    for (const Knot& k : motion[c]) s.cafes[c].trajectory.push_back({to_micro(k.t_s), to_micro(k.position_m)});
  }
  for (Pending& p : pending) {
    p.entry.position_m = to_micro(position_at(motion[p.cafe], p.entry.start_s));
    p.entry.end_position_m = p.track_end ? to_micro(position_at(motion[p.cafe], p.entry.end_s)) : p.entry.position_m;
  }

  std::stable_sort(pending.begin(), pending.end(), [](const Pending& a, const Pending& b) {
    if (a.entry.start_s != b.entry.start_s) return a.entry.start_s < b.entry.start_s;
    return a.task < b.task;
  });
  for (Pending& p : pending) s.cafes[p.cafe].tasks.push_back(std::move(p.entry));

  // sag at each entry's start: every CAFE where it is then, with the payloads it holds then
  const std::vector<PayloadHold> holds = payload_holds(sc, s);
  // (only the span around the CAFE is solved: the supports pin the cable); one solve per
  // entry, each on its own, in time order (the positions by walking along the trajectories),
  // on the hardware's threads
  std::vector<std::pair<int, ScheduledTask*>> entries;
  for (std::size_t c = 0; c < n; ++c) {
    for (ScheduledTask& e : s.cafes[c].tasks) entries.emplace_back(static_cast<int>(c), &e);
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const auto& a, const auto& b) { return a.second->start_s < b.second->start_s; });
  constexpr std::size_t kChunk = 64;
  parallel_for((entries.size() + kChunk - 1) / kChunk, 0, [&](std::size_t chunk) {
    std::vector<double> pos(n);
    std::vector<PositionCursor> at(motion.begin(), motion.end());
    for (std::size_t i = chunk * kChunk; i < std::min(entries.size(), (chunk + 1) * kChunk); ++i) {
      auto [c, e] = entries[i];
      for (std::size_t k = 0; k < n; ++k) pos[k] = at[k](e->start_s);
      e->sag_m = to_micro(static_sag_of(sc, pos, payloads_at(holds, n, e->start_s), c));
    }
  });
  return s;
}

namespace {

nlohmann::json num_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

}  // namespace

namespace {

/// Every command of a schedule in the order of `events`: time, then CAFE order; its
/// position in that order is its sequence number (from 1).
struct CommandRef {
  std::size_t cafe, k;
};

std::vector<CommandRef> command_order(const Schedule& s) {
  std::vector<CommandRef> out;
  for (std::size_t c = 0; c < s.cafes.size(); ++c) {
    for (std::size_t k = 0; k < s.cafes[c].commands.size(); ++k) out.push_back({c, k});
  }
  std::stable_sort(out.begin(), out.end(), [&](const CommandRef& a, const CommandRef& b) {
    return s.cafes[a.cafe].commands[a.k].t_s < s.cafes[b.cafe].commands[b.k].t_s;
  });
  return out;
}

}  // namespace

nlohmann::json schedule_to_json(const Schedule& s) {
  using nlohmann::json;
  json doc = {{"format", "cafes.schedule/2"}, {"generator", generator()}, {"scenario", s.scenario}};
  if (!s.start_time.empty()) doc["start_time"] = s.start_time;
  doc["status"] = s.status;
  doc["makespan_s"] = s.makespan_s;
  doc["lower_bound_s"] = s.lower_bound_s;
  doc["drive"] = {{"speed_mps", s.speed_mps}};
  doc["clamp"] = {{"switch_time_s", s.switch_time_s}, {"engage_delay_s", s.engage_delay_s}};
  if (!s.stopped.empty()) doc["stopped"] = s.stopped;
  const std::vector<CommandRef> order = command_order(s);
  std::vector<std::vector<std::size_t>> seq(s.cafes.size());
  for (std::size_t c = 0; c < s.cafes.size(); ++c) seq[c].resize(s.cafes[c].commands.size());
  for (std::size_t i = 0; i < order.size(); ++i) seq[order[i].cafe][order[i].k] = i + 1;
  auto command = [&](std::size_t c, std::size_t k, bool with_cafe) {
    const ClampCommand& cmd = s.cafes[c].commands[k];
    json j = {{"seq", seq[c][k]}, {"t_s", cmd.t_s}, {"effect_s", to_micro(cmd.t_s + s.engage_delay_s)}};
    if (with_cafe) j["cafe"] = s.cafes[c].id;
    j["clamp"] = to_string(cmd.clamp);
    j["direction"] = direction(cmd.clamp);
    return j;
  };
  json cafes = json::array();
  for (std::size_t c = 0; c < s.cafes.size(); ++c) {
    const CafeSchedule& cs = s.cafes[c];
    json commands = json::array(), trajectory = json::array(), tasks = json::array();
    for (std::size_t k = 0; k < cs.commands.size(); ++k) commands.push_back(command(c, k, false));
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
    json cafe = json::object();  // moved in, not copied: schedules of 10⁵ tasks stay fast to write
    cafe["id"] = cs.id;
    cafe["commands"] = std::move(commands);
    cafe["trajectory"] = std::move(trajectory);
    cafe["tasks"] = std::move(tasks);
    cafes.push_back(std::move(cafe));
  }
  doc["cafes"] = std::move(cafes);
  json events = json::array();
  for (const CommandRef& r : order) events.push_back(command(r.cafe, r.k, true));
  doc["events"] = std::move(events);
  return doc;
}

namespace {

/// The optional fields a written command carries besides `t_s` and `clamp`, checked
/// against them: `direction` against the clamp, `effect_s` against `t_s` + the schedule's
/// engage delay (to 1 µs). Returns `seq` (0 when absent).
std::size_t read_command_extras(const JsonView& k, double t_s, ClampState clamp, const Schedule& s,
                                bool delay_given) {
  // (messages built only on failure: a schedule has up to millions of commands)
  if (const auto d = k.find("direction")) {
    if (d->integer(-1, 1) != direction(clamp)) {
      d->fail("direction " + describe(d->json()) + " does not match clamp \"" + to_string(clamp) + "\" (" +
              std::to_string(direction(clamp)) + ")");
    }
  }
  if (const auto e = k.find("effect_s")) {
    if (!delay_given) e->fail("effect_s needs the schedule's clamp.engage_delay_s to be checked against");
    if (!(std::abs(e->number() - (t_s + s.engage_delay_s)) <= 1e-6)) {
      e->fail("effect_s " + describe(e->json()) + " is not t_s + engage_delay_s = " + describe(t_s) + " + " +
              describe(s.engage_delay_s));
    }
  }
  const auto q = k.find("seq");
  return q ? static_cast<std::size_t>(q->integer(1, 1000000000)) : 0;
}

}  // namespace

Schedule schedule_from_json(const JsonView& v) {
  v.expect_format("cafes.schedule/2");
  Schedule s;
  s.source = v.source();
  s.scenario = v.string_or("scenario", "");
  v.string_or("generator", "");  // who wrote it: any program may
  if (const auto t = v.find("start_time")) {
    std::string why;
    if (!UtcTime::parse(t->string(), &why)) t->fail(why);
    s.start_time = t->string();
  }
  if (const auto st = v.find("status")) {
    s.status = st->string();
    st->require(s.status == "optimal" || s.status == "feasible",
                "expected \"optimal\" or \"feasible\", got " + describe(st->json()));
  }
  s.stopped = v.string_or("stopped", "");
  s.makespan_s = v.non_negative("makespan_s");
  s.lower_bound_s = v.non_negative_or("lower_bound_s", 0.0);
  if (const auto d = v.find("drive")) s.speed_mps = d->positive_or("speed_mps", 0.0);
  bool delay_given = false;
  if (const auto c = v.find("clamp")) {
    s.switch_time_s = c->non_negative_or("switch_time_s", 0.0);
    s.engage_delay_s = c->non_negative_or("engage_delay_s", 0.0);
    delay_given = c->find("engage_delay_s").has_value();
  }
  struct Numbered {
    std::size_t seq, c, k;  // its seq, CAFE and command index
    double t_s;
  };
  std::vector<Numbered> numbered;                       // the commands with a seq
  std::unordered_map<std::size_t, std::size_t> seq_at;  // seq → index in `numbered`
  const JsonView cafes = v.at("cafes");
  auto command_path = [&](const Numbered& n) { return cafes.at(n.c).at("commands").at(n.k).path(); };
  auto note_seq = [&](const Numbered& n, const JsonView& k) {
    if (n.seq == 0) return;
    const auto [it, fresh] = seq_at.emplace(n.seq, numbered.size());
    if (!fresh) k.at("seq").fail("seq " + std::to_string(n.seq) + " is also at " + command_path(numbered[it->second]));
    numbered.push_back(n);
  };
  std::vector<std::vector<std::size_t>> seqs;
  for (const JsonView& c : cafes.items()) {
    c.expect_object();
    CafeSchedule cs;
    cs.id = c.at("id").nonempty_string();
    seqs.emplace_back();
    if (const auto cmds = c.find("commands")) {
      for (const JsonView& k : cmds->items()) {
        k.expect_object();
        const double t = k.number("t_s");
        const JsonView cl = k.at("clamp");
        const auto state = clamp_state_from_string(cl.string());
        if (!state) cl.fail("expected \"lower\", \"stationary\" or \"upper\", got " + describe(cl.json()));
        cs.commands.push_back({t, *state});
        seqs.back().push_back(read_command_extras(k, t, *state, s, delay_given));
        note_seq({seqs.back().back(), s.cafes.size(), cs.commands.size() - 1, t}, k);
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
  // sequence numbers follow time
  std::sort(numbered.begin(), numbered.end(), [](const Numbered& a, const Numbered& b) { return a.seq < b.seq; });
  for (std::size_t i = 1; i < numbered.size(); ++i) {
    const Numbered &a = numbered[i - 1], &b = numbered[i];
    if (b.t_s < a.t_s) {
      v.fail("seq " + std::to_string(b.seq) + " (" + command_path(b) + ", t_s " + describe(b.t_s) + ") comes before seq " +
             std::to_string(a.seq) + " (" + command_path(a) + ", t_s " + describe(a.t_s) +
             "): sequence numbers follow time");
    }
  }
  // `events` lists exactly the commands, merged in time order
  if (const auto events = v.find("events")) {
    // every command, by (CAFE id, t_s, clamp), those with the same key in document order
    std::map<std::string, int> rank;  // CAFE id → its place among the ids in order
    for (const CafeSchedule& cs : s.cafes) rank.emplace(cs.id, 0);
    int next = 0;
    for (auto& [id, r] : rank) r = next++;
    std::unordered_map<std::string, int> rank_of(rank.begin(), rank.end());
    struct Open {
      int cafe;  // rank of its id
      double t_s;
      ClampState clamp;
      std::size_t seq;
      std::size_t c;  // its CAFE's place in the schedule
      bool listed;
    };
    auto key_less = [](const Open& a, const Open& b) {
      return std::tie(a.cafe, a.t_s, a.clamp) < std::tie(b.cafe, b.t_s, b.clamp);
    };
    std::vector<Open> open;
    for (std::size_t c = 0; c < s.cafes.size(); ++c) {
      for (std::size_t k = 0; k < s.cafes[c].commands.size(); ++k) {
        const ClampCommand& cmd = s.cafes[c].commands[k];
        open.push_back({rank_of.at(s.cafes[c].id), cmd.t_s, cmd.clamp, seqs[c][k], c, false});
      }
    }
    std::stable_sort(open.begin(), open.end(), key_less);
    double last = -std::numeric_limits<double>::infinity();
    for (const JsonView& e : events->items()) {
      e.expect_object();
      const double t = e.number("t_s");
      if (!(t >= last)) {
        e.at("t_s").fail("events are in time order; " + describe(t) + " s comes after " + describe(last) + " s");
      }
      last = t;
      const std::string cafe = e.at("cafe").nonempty_string();
      const JsonView cl = e.at("clamp");
      const auto state = clamp_state_from_string(cl.string());
      if (!state) cl.fail("expected \"lower\", \"stationary\" or \"upper\", got " + describe(cl.json()));
      const std::size_t q = read_command_extras(e, t, *state, s, delay_given);
      const auto r = rank_of.find(cafe);
      auto [from, to] = r == rank_of.end() ? std::pair{open.end(), open.end()}
                                           : std::equal_range(open.begin(), open.end(),
                                                              Open{r->second, t, *state, 0, 0, false}, key_less);
      from = std::find_if(from, to, [](const Open& o) { return !o.listed; });
      if (from == to) {
        e.fail("no command of CAFE \"" + cafe + "\" switches to \"" + to_string(*state) + "\" at " + describe(t) +
               " s");
      }
      const auto match =
          q == 0 ? from : std::find_if(from, to, [q](const Open& o) { return !o.listed && o.seq == q; });
      if (match == to) {
        e.at("seq").fail("the command it lists has " +
                         (from->seq ? "seq " + std::to_string(from->seq) : std::string("no seq")));
      }
      match->listed = true;
    }
    const auto missing = std::find_if(open.begin(), open.end(), [](const Open& o) { return !o.listed; });
    if (missing != open.end()) {
      events->fail("the command of CAFE \"" + s.cafes[missing->c].id + "\" at " + describe(missing->t_s) +
                   " s is missing");
    }
  }
  v.expect_all_read();
  return s;
}

Schedule load_schedule_file(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  return schedule_from_json(JsonView(doc, path));
}

}  // namespace cafes
