// Scenario loading (`cafes.scenario/1`) with the full validation docs/formats.md lists.
//
// Order of checks: structure and types of every field first (InputError naming the
// JSON path), then cross-references (ids, `after`), then geometry (starts, zones,
// cooperative spans), then what the rig can physically do (clamp holding), then
// time bounds (due times). Problems that need the whole problem to see (a task
// hemmed in by the other CAFEs, a precedence chain that overruns a due time) are
// Infeasible (exit 1).
#include "cafes/planner/motion/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <tuple>

#include "cafes/core/error.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/core/format.hpp"

namespace cafes {

const char* to_string(TaskKind kind) {
  switch (kind) {
    case TaskKind::visit: return "visit";
    case TaskKind::carry: return "carry";
    case TaskKind::mirror: return "mirror";
  }
  return "?";
}

int Scenario::cafe_index(const std::string& id) const {
  for (std::size_t i = 0; i < cafes.size(); ++i) {
    if (cafes[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

int Scenario::task_index(const std::string& id) const {
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (tasks[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

double Scenario::required_distance_m(int left, int right) const {
  return 0.5 * (cafes[left].length_m + cafes[right].length_m) + rig.min_gap_m;
}

double Scenario::member_offset_m(int member, int crew, double separation_m) {
  return (member - 0.5 * (crew - 1)) * separation_m;
}

namespace {

constexpr double kTol = 1e-9;

std::string range(double lo, double hi) { return "[" + fmt(lo) + ", " + fmt(hi) + "]"; }

bool clamp_contact_described(const JsonView& rig_json) {
  const auto clamp = rig_json.find("clamp");
  if (!clamp || !clamp->is_object()) return false;
  for (const char* key : {"cam_radius_m", "pad_modulus_Pa", "pad_deformation_m", "friction"}) {
    if (clamp->find(key)) return true;
  }
  return false;
}

/// The rig's JSON object (inline, or re-read from the referenced file) to look at which
/// clamp fields were given.
bool rig_clamp_contact_described(const JsonView& rig_view, const std::string& including_file) {
  if (rig_view.is_object()) return clamp_contact_described(rig_view);
  std::filesystem::path p(rig_view.string());
  if (p.is_relative() && including_file != "-" && !including_file.empty()) {
    p = std::filesystem::path(including_file).parent_path() / p;
  }
  const nlohmann::json doc = read_json_file(p.string());
  return clamp_contact_described(JsonView(doc, p.string()));
}

}  // namespace

Scenario scenario_from_json(const JsonView& v) {
  v.expect_format("cafes.scenario/1");
  Scenario sc;
  sc.source = v.source();
  if (const auto n = v.find("name")) {
    sc.name = n->string();
  } else if (!v.source().empty() && v.source() != "-") {
    sc.name = std::filesystem::path(v.source()).stem().string();
  }
  v.string_or("description", "");  // free text for people, checked to be a string

  // ---- rig
  const JsonView rig_view = v.at("rig");
  sc.rig = rig_from_inline_or_path(rig_view, v.source());
  const Rig& rig = sc.rig;
  const bool check_clamp = rig_clamp_contact_described(rig_view, v.source());

  // ---- options
  if (const auto o = v.find("options")) {
    o->expect_object();
    sc.options.time_limit_s = o->positive_or("time_limit_s", sc.options.time_limit_s);
    if (const auto s = o->find("seed")) sc.options.seed = static_cast<std::uint64_t>(s->integer(0, 9007199254740991LL));
    sc.options.stagger_s = o->non_negative_or("stagger_s", sc.options.stagger_s);
  }

  // ---- CAFEs
  const JsonView cafes_view = v.at("cafes");
  cafes_view.expect_array();
  cafes_view.require(cafes_view.size() > 0, "needs at least one CAFE");
  std::vector<CafeSpec> raw;
  std::vector<JsonView> raw_view;
  std::map<std::string, std::string> seen_cafe;
  for (const JsonView& c : cafes_view.items()) {
    c.expect_object();
    CafeSpec cs;
    const JsonView idv = c.at("id");
    cs.id = idv.nonempty_string();
    if (const auto it = seen_cafe.find(cs.id); it != seen_cafe.end()) {
      idv.fail("duplicate CAFE id \"" + cs.id + "\" (also at " + it->second + ")");
    }
    seen_cafe.emplace(cs.id, c.path());
    cs.position_m = c.number("position_m");
    if (const auto m = c.find("mass_kg")) cs.mass_kg = m->positive();
    c.plausible("mass_kg", {0.05, 100, "kg"});
    cs.length_m = c.non_negative_or("length_m", 0.0);
    cs.ready_s = c.non_negative_or("ready_s", 0.0);
    cs.zone_min_m = rig.travel_min_m;
    cs.zone_max_m = rig.travel_max_m;
    if (const auto z = c.find("zone_m")) {
      z->require(z->is_array() && z->size() == 2, "expected [min, max] in metres, got " + describe(z->json()));
      const double a = z->at(0).number(), b = z->at(1).number();
      z->require(a < b, "zone min must be below max, got " + describe(z->json()));
      z->require(b >= rig.travel_min_m && a <= rig.travel_max_m,
                 "zone " + range(a, b) + " lies outside the rig's travel range " +
                     range(rig.travel_min_m, rig.travel_max_m));
      cs.has_zone = true;
      cs.zone_min_m = std::max(a, rig.travel_min_m);
      cs.zone_max_m = std::min(b, rig.travel_max_m);
    }
    const JsonView pv = c.at("position_m");
    pv.require(cs.position_m >= rig.travel_min_m - kTol && cs.position_m <= rig.travel_max_m + kTol,
               "start position " + fmt(cs.position_m) + " m is outside the rig's travel range " +
                   range(rig.travel_min_m, rig.travel_max_m) + " m");
    pv.require(cs.position_m >= cs.zone_min_m - kTol && cs.position_m <= cs.zone_max_m + kTol,
               "start position " + fmt(cs.position_m) + " m is outside the CAFE's zone " +
                   range(cs.zone_min_m, cs.zone_max_m) + " m");
    if (check_clamp) {
      const HoldingCheck h = clamp_holding(rig, cs.mass_kg, 0.0);
      if (!h.holds()) {
        (c.find("mass_kg") ? *c.find("mass_kg") : c).fail("the rig's clamp cannot hold this CAFE: holding force " + fmt(h.holding_force_N) +
                             " N < required " + fmt(h.required_force_N) + " N (mass " + fmt(cs.mass_kg) +
                             " kg at clamp-on)");
      }
    }
    raw.push_back(cs);
    raw_view.push_back(c);
  }
  // Sort left to right (stable: equal positions keep their order and then fail the overlap check).
  std::vector<int> order(raw.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return raw[a].position_m < raw[b].position_m; });
  std::vector<JsonView> cafe_view;
  for (int i : order) {
    sc.cafes.push_back(raw[i]);
    cafe_view.push_back(raw_view[i]);
  }
  const int n_cafes = static_cast<int>(sc.cafes.size());
  for (int i = 0; i + 1 < n_cafes; ++i) {
    const double need = sc.required_distance_m(i, i + 1);
    const double have = sc.cafes[i + 1].position_m - sc.cafes[i].position_m;
    if (have < need - kTol) {
      cafe_view[i + 1].at("position_m").fail("start positions overlap: CAFE \"" + sc.cafes[i + 1].id + "\" at " +
                           fmt(sc.cafes[i + 1].position_m) + " m and \"" + sc.cafes[i].id + "\" at " +
                           fmt(sc.cafes[i].position_m) + " m are " + fmt(have) +
                           " m apart, bodies and min_gap need " + fmt(need) + " m");
    }
  }
  // Where each CAFE can be at all, given zones, travel and the other CAFEs' bodies.
  std::vector<double> reach_lo(n_cafes), reach_hi(n_cafes);
  for (int i = 0; i < n_cafes; ++i) {
    reach_lo[i] = sc.cafes[i].zone_min_m;
    if (i > 0) reach_lo[i] = std::max(reach_lo[i], reach_lo[i - 1] + sc.required_distance_m(i - 1, i));
  }
  for (int i = n_cafes - 1; i >= 0; --i) {
    reach_hi[i] = sc.cafes[i].zone_max_m;
    if (i + 1 < n_cafes) reach_hi[i] = std::min(reach_hi[i], reach_hi[i + 1] - sc.required_distance_m(i, i + 1));
  }

  // ---- tasks: fields
  const JsonView tasks_view = v.at("tasks");
  tasks_view.expect_array();
  const std::vector<JsonView> task_items = tasks_view.items();
  std::map<std::string, std::string> seen_task;
  std::vector<std::vector<std::pair<std::string, JsonView>>> after_names(task_items.size());
  for (std::size_t ti = 0; ti < task_items.size(); ++ti) {
    const JsonView& t = task_items[ti];
    t.expect_object();
    TaskSpec ts;
    const JsonView idv = t.at("id");
    ts.id = idv.nonempty_string();
    if (const auto it = seen_task.find(ts.id); it != seen_task.end()) {
      idv.fail("duplicate task id \"" + ts.id + "\" (also at " + it->second + ")");
    }
    seen_task.emplace(ts.id, t.path());

    const std::string kind = t.string_or("kind", "visit");
    if (kind == "visit") {
      ts.kind = TaskKind::visit;
    } else if (kind == "carry") {
      ts.kind = TaskKind::carry;
    } else if (kind == "mirror") {
      ts.kind = TaskKind::mirror;
    } else {
      t.at("kind").fail("unknown task kind \"" + kind + "\" (expected \"visit\", \"carry\" or \"mirror\")");
    }

    if (ts.kind == TaskKind::mirror) {
      const auto c = t.find("center_m");
      const auto p = t.find("position_m");
      if (c && p) t.fail("give center_m or position_m for a mirror task, not both");
      if (!c && !p) t.at("center_m");  // throws: missing
      ts.position_m = (c ? *c : *p).number();
      ts.from_separation_m = t.positive("from_separation_m");
      ts.to_separation_m = t.positive("to_separation_m");
      if (const auto d = t.find("duration_s")) {
        d->require(d->number() == 0.0, "a mirror task has no dwell (its time is the move itself); got " +
                                           describe(d->json()));
      }
    } else {
      ts.position_m = t.number("position_m");
      ts.duration_s = t.non_negative("duration_s");
    }
    if (ts.kind == TaskKind::carry) {
      ts.to_m = t.number("to_m");
      ts.place_duration_s = t.non_negative_or("place_duration_s", ts.duration_s);
    } else if (t.find("to_m")) {
      t.at("to_m").fail(std::string("only carry tasks have a destination; this task is a ") + to_string(ts.kind));
    }

    // crew: "cafe" (one id) or "cafes" (a count or a list of ids)
    const auto one = t.find("cafe");
    const auto many = t.find("cafes");
    if (one && many) t.fail("give either \"cafe\" or \"cafes\", not both");
    std::vector<std::pair<std::string, JsonView>> names;  // (id, where given)
    if (one) {
      names.emplace_back(one->nonempty_string(), *one);
    } else if (many) {
      if (many->is_number()) {
        ts.crew = static_cast<int>(many->integer(1, 1000000));
      } else {
        many->require(many->is_array(), "expected a CAFE count or a list of CAFE ids, got " + describe(many->json()));
        many->require(many->size() > 0, "the list of CAFEs is empty");
        for (const JsonView& m : many->items()) names.emplace_back(m.nonempty_string(), m);
      }
    }
    if (!names.empty()) {
      ts.crew = static_cast<int>(names.size());
      std::set<int> idx;
      for (const auto& [name, where] : names) {
        const int k = sc.cafe_index(name);
        if (k < 0) where.fail("unknown CAFE \"" + name + "\"");
        if (!idx.insert(k).second) where.fail("CAFE \"" + name + "\" is listed twice");
      }
      ts.cafes.assign(idx.begin(), idx.end());  // left to right
      for (std::size_t m = 1; m < ts.cafes.size(); ++m) {
        if (ts.cafes[m] != ts.cafes[m - 1] + 1) {
          (one ? *one : *many)
              .fail("cooperative members must be neighbours on the line (CAFEs cannot pass each other), but \"" +
                    sc.cafes[ts.cafes[m - 1] + 1].id + "\" stands between \"" + sc.cafes[ts.cafes[m - 1]].id +
                    "\" and \"" + sc.cafes[ts.cafes[m]].id + "\"");
        }
      }
    }
    if (ts.crew > n_cafes) {
      (many ? *many : t).fail("the task needs " + std::to_string(ts.crew) + " CAFEs but the scenario has only " +
                              std::to_string(n_cafes));
    }
    if (ts.kind == TaskKind::mirror && ts.crew != 2) {
      (many ? *many : (one ? *one : t))
          .fail("a mirror task needs exactly 2 CAFEs, got " + std::to_string(ts.crew) +
                (many || one ? "" : " (give \"cafes\": 2 or two ids)"));
    }
    if (ts.kind != TaskKind::mirror) {
      if (ts.crew >= 2) {
        ts.separation_m = t.positive("separation_m");
      } else if (const auto s = t.find("separation_m")) {
        ts.separation_m = s->non_negative();
      }
    }
    ts.release_s = t.non_negative_or("release_s", 0.0);
    if (const auto d = t.find("due_s")) ts.due_s = d->non_negative();
    ts.payload_kg = t.non_negative_or("payload_kg", 0.0);
    t.plausible("payload_kg", {0, 1000, "kg"});
    if (const auto a = t.find("after")) {
      a->expect_array();
      for (const JsonView& x : a->items()) after_names[ti].emplace_back(x.nonempty_string(), x);
    }
    sc.tasks.push_back(std::move(ts));
  }
  v.expect_all_read();  // every field is read: a misspelt key is reported before the checks that follow

  // ---- precedence: resolve and look for cycles
  const int n_tasks = static_cast<int>(sc.tasks.size());
  for (int ti = 0; ti < n_tasks; ++ti) {
    std::set<int> seen;
    for (const auto& [name, x] : after_names[ti]) {
      const int j = sc.task_index(name);
      if (j < 0) x.fail("unknown task \"" + name + "\" in after");
      if (seen.insert(j).second) sc.tasks[ti].after.push_back(j);
    }
  }
  std::vector<int> topo;  // tasks in an order compatible with `after`
  {
    std::vector<int> state(n_tasks, 0);  // 0 new, 1 on stack, 2 done
    std::vector<int> stack;
    std::vector<std::size_t> next(n_tasks, 0);
    for (int root = 0; root < n_tasks; ++root) {
      if (state[root]) continue;
      stack.push_back(root);
      state[root] = 1;
      while (!stack.empty()) {
        const int u = stack.back();
        if (next[u] < sc.tasks[u].after.size()) {
          const int w = sc.tasks[u].after[next[u]++];
          if (state[w] == 1) {
            // stack[k] needs stack[k+1]; u needs w: the cycle is w ... u w.
            const auto pos = std::find(stack.begin(), stack.end(), w);
            std::string chain;
            for (auto it = pos; it != stack.end(); ++it) chain += "\"" + sc.tasks[*it].id + "\" after ";
            chain += "\"" + sc.tasks[w].id + "\"";
            task_items[u].at("after").fail("cyclic precedence: " + chain);
          }
          if (state[w] == 0) {
            state[w] = 1;
            stack.push_back(w);
          }
        } else {
          state[u] = 2;
          topo.push_back(u);
          stack.pop_back();
        }
      }
    }
  }

  // ---- geometry of every task
  const double tmin = rig.travel_min_m, tmax = rig.travel_max_m;
  const double v_mps = rig.drive.speed_mps;
  // earliest time CAFE c can stand at x (ignoring the others), s
  auto arrival = [&](int c, double x) {
    const CafeSpec& cs = sc.cafes[c];
    if (std::abs(cs.position_m - x) <= kTol) return cs.ready_s;
    return cs.ready_s + rig.clamp.engage_delay_s + std::abs(cs.position_m - x) / v_mps;
  };
  std::vector<double> own_start(n_tasks), work(n_tasks);  // earliest start ignoring precedence; time in the task
  for (int ti = 0; ti < n_tasks; ++ti) {
    TaskSpec& ts = sc.tasks[ti];
    const JsonView& t = task_items[ti];
    const int k = ts.crew;
    // Member offsets at the (first) working position and, for carry / mirror, at the second.
    std::vector<double> off_a(k), off_b(k);
    double pos_a = ts.position_m, pos_b = ts.position_m;
    std::string what_a = "position_m", what_b = "position_m";
    for (int m = 0; m < k; ++m) {
      if (ts.kind == TaskKind::mirror) {
        off_a[m] = Scenario::member_offset_m(m, 2, ts.from_separation_m);
        off_b[m] = Scenario::member_offset_m(m, 2, ts.to_separation_m);
      } else {
        off_a[m] = off_b[m] = Scenario::member_offset_m(m, k, ts.separation_m);
      }
    }
    if (ts.kind == TaskKind::carry) pos_b = ts.to_m, what_b = "to_m";
    if (ts.kind == TaskKind::mirror) what_a = what_b = t.find("center_m") ? "center_m" : "position_m";

    // the bare point(s) inside the travel range
    for (const auto& [p, what] : {std::pair{pos_a, what_a}, std::pair{pos_b, what_b}}) {
      t.at(what).require(p >= tmin - kTol && p <= tmax + kTol,
                         fmt(p) + " m is outside the rig's travel range " + range(tmin, tmax) + " m");
    }
    // eligible crews: windows of k neighbours (the fixed one, or any) whose bodies fit the separation(s)
    std::vector<int> windows;
    std::vector<std::pair<std::string, double>> seps;  // (field, value)
    if (ts.kind == TaskKind::mirror) {
      seps = {{"from_separation_m", ts.from_separation_m}, {"to_separation_m", ts.to_separation_m}};
    } else if (k >= 2) {
      seps = {{"separation_m", ts.separation_m}};
    }
    {
      std::vector<int> candidates;
      if (!ts.cafes.empty()) {
        candidates.push_back(ts.cafes.front());
      } else {
        for (int c = 0; c + k <= n_cafes; ++c) candidates.push_back(c);
      }
      double best_need = std::numeric_limits<double>::infinity();  // smallest separation any candidate needs
      for (int w : candidates) {
        double need = 0;
        for (int m = 0; m + 1 < k; ++m) need = std::max(need, sc.required_distance_m(w + m, w + m + 1));
        best_need = std::min(best_need, need);
        bool ok = true;
        for (const auto& [field, sep] : seps) ok = ok && sep >= need - kTol;
        if (ok) windows.push_back(w);
      }
      if (windows.empty()) {
        for (const auto& [field, sep] : seps) {
          t.at(field).require(sep >= best_need - kTol,
                              "separation " + fmt(sep) + " m is below what the CAFE bodies and min_gap need (" +
                                  fmt(best_need) + " m between neighbouring centres)");
        }
      }
    }
    // crew span vs travel
    for (const auto& [p, off, field] : {std::tuple{pos_a, &off_a, what_a}, std::tuple{pos_b, &off_b, what_b}}) {
      if (k < 2) break;
      const double lo = p + off->front(), hi = p + off->back();
      t.at(field).require(lo >= tmin - kTol && hi <= tmax + kTol,
                          "the crew of " + std::to_string(k) + " spans " + range(lo, hi) +
                              " m there, beyond the rig's travel range " + range(tmin, tmax) + " m");
    }
    auto fits = [&](int first, const std::vector<double>& lo, const std::vector<double>& hi) {
      for (int m = 0; m < k; ++m) {
        const int c = first + m;
        for (const auto& [p, off] : {std::pair{pos_a, &off_a}, std::pair{pos_b, &off_b}}) {
          const double x = p + (*off)[m];
          if (x < lo[c] - kTol || x > hi[c] + kTol) return false;
        }
      }
      return true;
    };
    std::vector<double> zlo(n_cafes), zhi(n_cafes);
    for (int c = 0; c < n_cafes; ++c) zlo[c] = sc.cafes[c].zone_min_m, zhi[c] = sc.cafes[c].zone_max_m;
    bool in_zone = false, reachable = false;
    for (int w : windows) {
      in_zone = in_zone || fits(w, zlo, zhi);
      reachable = reachable || fits(w, reach_lo, reach_hi);
    }
    std::string crew_text = ts.cafes.empty() ? (k == 1 ? "any CAFE" : "any " + std::to_string(k) + " neighbours")
                                             : "CAFE" + std::string(k > 1 ? "s" : "");
    if (!ts.cafes.empty()) {
      for (int c : ts.cafes) crew_text += " \"" + sc.cafes[c].id + "\" " + range(zlo[c], zhi[c]);
    }
    if (!in_zone) {
      t.at(what_a).fail("the task is outside every eligible zone: " + crew_text +
                        (ts.kind == TaskKind::visit ? "" : " (" + what_a + " " + fmt(pos_a) + " m, " + what_b + " " +
                                                               fmt(pos_b) + " m)"));
    }
    if (!reachable) {
      std::ostringstream os;
      os << "task \"" << ts.id << "\": no eligible crew can reach " << fmt(pos_a) << " m";
      if (pos_b != pos_a) os << " and " << fmt(pos_b) << " m";
      os << " without passing another CAFE; reachable ranges:";
      for (int w : windows) {
        for (int m = 0; m < k; ++m) {
          os << " \"" << sc.cafes[w + m].id << "\" " << range(reach_lo[w + m], reach_hi[w + m]);
        }
        if (windows.size() > 4) break;
      }
      throw Infeasible(os.str());
    }

    // a crew that moves together needs all its members on a moving strand at once
    const bool moves_together = (ts.kind == TaskKind::carry && k >= 2 && std::abs(ts.to_m - ts.position_m) > kTol) ||
                                (ts.kind == TaskKind::mirror && ts.from_separation_m != ts.to_separation_m);
    if (moves_together && rig.drive.max_clamped && *rig.drive.max_clamped < k) {
      throw Infeasible("task \"" + ts.id + "\": its crew of " + std::to_string(k) +
                       " must ride the moving strands together, but the drive allows only " +
                       std::to_string(*rig.drive.max_clamped) + " CAFE(s) clamped on at once (max_clamped)");
    }

    // clamp holding with the payload (each member carries its share while moving)
    if (check_clamp && ts.kind == TaskKind::carry && ts.payload_kg > 0) {
      std::vector<int> who;
      if (!ts.cafes.empty()) {
        who = ts.cafes;
      } else {
        for (int c = 0; c < n_cafes; ++c) who.push_back(c);
      }
      bool some = false;
      double worst_need = 0, hold = 0;
      for (int c : who) {
        const HoldingCheck h = clamp_holding(rig, sc.cafes[c].mass_kg, ts.payload_kg / k);
        hold = h.holding_force_N;
        worst_need = std::max(worst_need, h.required_force_N);
        some = some || h.holds();
      }
      if (!some) {
        t.at("payload_kg").fail("the rig's clamp cannot hold a CAFE carrying its share " + fmt(ts.payload_kg / k) +
                                " kg of the payload: holding force " + fmt(hold) + " N < required " +
                                fmt(worst_need) + " N");
      }
    }

    // earliest start and end of the task on its own
    double best_start = std::numeric_limits<double>::infinity();
    for (int w : windows) {
      if (!fits(w, reach_lo, reach_hi)) continue;
      double s = ts.release_s;
      for (int m = 0; m < k; ++m) s = std::max(s, arrival(w + m, pos_a + off_a[m]));
      best_start = std::min(best_start, s);
    }
    own_start[ti] = best_start;
    switch (ts.kind) {
      case TaskKind::visit: work[ti] = ts.duration_s; break;
      case TaskKind::carry:
        work[ti] = ts.duration_s + std::abs(ts.to_m - ts.position_m) / v_mps + ts.place_duration_s;
        break;
      case TaskKind::mirror:
        work[ti] = 0.5 * std::abs(ts.to_separation_m - ts.from_separation_m) / v_mps;
        break;
    }
    if (ts.due_s) {
      const JsonView d = t.at("due_s");
      if (*ts.due_s < ts.release_s + work[ti] - kTol) {
        d.fail("due time " + fmt(*ts.due_s) + " s cannot be met: release " + fmt(ts.release_s) + " s + " +
               (ts.kind == TaskKind::visit ? "duration " : "task time ") + fmt(work[ti]) + " s = " +
               fmt(ts.release_s + work[ti]) + " s");
      }
      if (*ts.due_s < best_start + work[ti] - kTol) {
        d.fail("due time " + fmt(*ts.due_s) + " s cannot be met: the nearest eligible crew can start at " +
               fmt(best_start) + " s at the earliest (travel at " + fmt(v_mps) + " m/s), so the task ends at " +
               fmt(best_start + work[ti]) + " s or later");
      }
    }
  }

  // ---- precedence chains against due times (needs the whole problem: Infeasible)
  std::vector<double> earliest_end(n_tasks, 0);
  for (int ti : topo) {  // topo lists every task after all it depends on
    double s = own_start[ti];
    for (int j : sc.tasks[ti].after) s = std::max(s, earliest_end[j]);
    earliest_end[ti] = s + work[ti];
    const TaskSpec& ts = sc.tasks[ti];
    if (ts.due_s && *ts.due_s < earliest_end[ti] - kTol) {
      throw Infeasible("task \"" + ts.id + "\" cannot meet its due time " + fmt(*ts.due_s) +
                       " s: the tasks it must follow end no earlier than " + fmt(s) + " s, so it ends at " +
                       fmt(earliest_end[ti]) + " s or later");
    }
  }
  return sc;
}

Scenario load_scenario_file(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  return scenario_from_json(JsonView(doc, path));
}

}  // namespace cafes
