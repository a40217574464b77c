// Scenario loading (`cafes.scenario/1`) and validation.
//
// The loader is a set of per-entity readers (options, CAFE, task) that check what only
// the document can get wrong — types, missing fields, unknown kinds, ids that name
// nothing — and build the typed Scenario. `validate()` then checks everything a typed
// scenario can get wrong, whether it was read or built in code: values and their
// ranges, duplicate ids, the CAFEs' order and starts, crews, cyclic `after`, task
// geometry (travel, zones, separations, reach), loads (check_cafe_load: masses,
// payloads, clamp holding) and due times. Problems that need the whole problem to see
// (a task hemmed in by the other CAFEs, a precedence chain that overruns a due time)
// are Infeasible (exit 1).
#include "cafes/planner/motion/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <tuple>
#include <unordered_map>

#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/models/clamp_force.hpp"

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

/// How the document spelt what the typed scenario keeps, for the paths in messages.
/// Without a document: the canonical spelling (CAFEs in their order, "cafes", "center_m").
struct Spelling {
  std::vector<int> cafe_index;          ///< document index of each (sorted) CAFE
  std::vector<std::string> crew_key;    ///< per task: "cafe" or "cafes" (the crew), "" when not given
  std::vector<std::string> center_key;  ///< per mirror task: "center_m" or "position_m"
};

/// JSON paths of a scenario's fields ("scenario.json: $.tasks[3].payload_kg").
class Paths {
 public:
  Paths(const Scenario& sc, const Spelling& sp) : sc_(sc), sp_(sp) {}

  std::string root(const std::string& path) const { return sc_.source.empty() ? path : sc_.source + ": " + path; }
  /// Index of CAFE i (sorted) in the document's list.
  int doc_index(int i) const { return i < static_cast<int>(sp_.cafe_index.size()) ? sp_.cafe_index[i] : i; }
  std::string cafe(int i, const std::string& field = "") const {
    return root("$.cafes[" + std::to_string(doc_index(i)) + "]" + (field.empty() ? "" : "." + field));
  }
  std::string task(int t, const std::string& field = "") const {
    return root("$.tasks[" + std::to_string(t) + "]" + (field.empty() ? "" : "." + field));
  }
  /// Where the task names its crew ("cafe" / "cafes"), else the task itself.
  std::string crew(int t) const {
    const std::string key = t < static_cast<int>(sp_.crew_key.size()) ? sp_.crew_key[t] : "cafes";
    return key.empty() ? task(t) : task(t, key);
  }
  /// The field holding the task's first working position.
  std::string position_key(int t) const {
    if (sc_.tasks[t].kind != TaskKind::mirror) return "position_m";
    return t < static_cast<int>(sp_.center_key.size()) && !sp_.center_key[t].empty() ? sp_.center_key[t] : "center_m";
  }

 private:
  const Scenario& sc_;
  const Spelling& sp_;
};

// The checks below take the place (a JSON path) and the reason either as text or as a
// callable that makes the text: the checks run for every task, and their messages are
// needed only when one fails.
const std::string& text(const std::string& s) { return s; }
std::string text(const char* s) { return s; }
template <std::invocable Make>
std::string text(const Make& make) {
  return make();
}

template <class Where, class Reason>
void require(bool ok, const Where& where, const Reason& reason) {
  if (!ok) throw InputError(text(where), text(reason));
}

template <class Where>
void require_positive(double x, const Where& where) {
  require(std::isfinite(x) && x > 0, where, [x] { return "must be a finite number > 0, got " + fmt(x); });
}

template <class Where>
void require_non_negative(double x, const Where& where) {
  require(std::isfinite(x) && x >= 0, where, [x] { return "must be a finite number >= 0, got " + fmt(x); });
}

template <class Where>
void require_finite(double x, const Where& where) {
  require(std::isfinite(x), where, [x] { return "must be a finite number, got " + fmt(x); });
}

// ---------------------------------------------------------------- readers

ScenarioOptions read_options(const JsonView& o) {
  o.expect_object();
  ScenarioOptions opt;
  opt.time_limit_s = o.number_or("time_limit_s", opt.time_limit_s);
  if (const auto s = o.find("seed")) opt.seed = static_cast<std::uint64_t>(s->integer(0, 9007199254740991LL));
  opt.stagger_s = o.number_or("stagger_s", opt.stagger_s);
  return opt;
}

CafeSpec read_cafe(const JsonView& c, const Rig& rig) {
  c.expect_object();
  CafeSpec cs;
  cs.id = c.at("id").nonempty_string();
  cs.position_m = c.number("position_m");
  cs.mass_kg = c.number_or("mass_kg", cs.mass_kg);
  c.plausible("mass_kg", {0.05, 100, "kg"});
  cs.length_m = c.number_or("length_m", 0.0);
  cs.ready_s = c.number_or("ready_s", 0.0);
  cs.zone_min_m = rig.travel_min_m;
  cs.zone_max_m = rig.travel_max_m;
  if (const auto z = c.find("zone_m")) {
    z->require(z->is_array() && z->size() == 2, "expected [min, max] in metres, got " + describe(z->json()));
    const double a = z->at(0).number(), b = z->at(1).number();
    z->require(a < b, "zone min must be below max, got " + describe(z->json()));
    z->require(b >= rig.travel_min_m && a <= rig.travel_max_m,
               "zone " + range(a, b) + " lies outside the rig's travel range " +
                   range(rig.travel_min_m, rig.travel_max_m));
    // the zone as the CAFE can use it: within the travel range
    cs.has_zone = true;
    cs.zone_min_m = std::max(a, rig.travel_min_m);
    cs.zone_max_m = std::min(b, rig.travel_max_m);
  }
  return cs;
}

/// A task's fields; crew ids resolved against `sc.cafes`, `after` ids left in `after_ids`
/// (resolved once every task is read).
TaskSpec read_task(const JsonView& t, const Scenario& sc, std::vector<std::pair<std::string, JsonView>>& after_ids,
                   std::string& crew_key, std::string& center_key) {
  t.expect_object();
  TaskSpec ts;
  ts.id = t.at("id").nonempty_string();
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
    center_key = c ? "center_m" : "position_m";
    ts.position_m = (c ? *c : *p).number();
    ts.from_separation_m = t.number("from_separation_m");
    ts.to_separation_m = t.number("to_separation_m");
    ts.duration_s = t.number_or("duration_s", 0.0);  // validate(): a mirror has no dwell
  } else {
    ts.position_m = t.number("position_m");
    ts.duration_s = t.number("duration_s");
  }
  if (ts.kind == TaskKind::carry) {
    ts.to_m = t.number("to_m");
    ts.place_duration_s = t.number_or("place_duration_s", ts.duration_s);
  } else if (t.find("to_m")) {
    t.at("to_m").fail(std::string("only carry tasks have a destination; this task is a ") + to_string(ts.kind));
  }

  // crew: "cafe" (one id) or "cafes" (a count or a list of ids)
  const auto one = t.find("cafe");
  const auto many = t.find("cafes");
  if (one && many) t.fail("give either \"cafe\" or \"cafes\", not both");
  crew_key = one ? "cafe" : many ? "cafes" : "";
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
  }
  if (ts.kind != TaskKind::mirror) {
    if (ts.crew >= 2) {
      ts.separation_m = t.number("separation_m");
    } else {
      ts.separation_m = t.number_or("separation_m", 0.0);
    }
  }
  ts.release_s = t.number_or("release_s", 0.0);
  if (const auto d = t.find("due_s")) ts.due_s = d->number();
  ts.payload_kg = t.number_or("payload_kg", 0.0);
  t.plausible("payload_kg", {0, 1000, "kg"});
  if (const auto a = t.find("after")) {
    a->expect_array();
    for (const JsonView& x : a->items()) after_ids.emplace_back(x.nonempty_string(), x);
  }
  return ts;
}

// ---------------------------------------------------------------- validation

/// The interval CAFE i's centre stays in: its zone (when it has one) within the travel range.
double zone_lo(const Scenario& sc, int i) {
  const CafeSpec& c = sc.cafes[i];
  return c.has_zone ? std::max(c.zone_min_m, sc.rig.travel_min_m) : sc.rig.travel_min_m;
}
double zone_hi(const Scenario& sc, int i) {
  const CafeSpec& c = sc.cafes[i];
  return c.has_zone ? std::min(c.zone_max_m, sc.rig.travel_max_m) : sc.rig.travel_max_m;
}

void validate_options(const Scenario& sc, const Paths& at) {
  require_positive(sc.options.time_limit_s, at.root("$.options.time_limit_s"));
  require_non_negative(sc.options.stagger_s, at.root("$.options.stagger_s"));
}

void validate_cafes(const Scenario& sc, const Paths& at) {
  const Rig& rig = sc.rig;
  const int n = static_cast<int>(sc.cafes.size());
  require(n > 0, at.root("$.cafes"), "needs at least one CAFE");
  // in document order, so that a duplicate is reported where it appears second
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return at.doc_index(a) < at.doc_index(b); });
  std::map<std::string, int> seen;
  for (int i : order) {
    const CafeSpec& c = sc.cafes[i];
    require(!c.id.empty(), at.cafe(i, "id"), "must not be empty");
    if (const auto it = seen.find(c.id); it != seen.end()) {
      throw InputError(at.cafe(i, "id"), "duplicate CAFE id \"" + c.id + "\" (also at " + at.cafe(it->second) + ")");
    }
    seen.emplace(c.id, i);
  }
  for (int i : order) {
    const CafeSpec& c = sc.cafes[i];
    require_finite(c.position_m, at.cafe(i, "position_m"));
    check_cafe_load(rig, c.mass_kg, 0.0, at.cafe(i, "mass_kg"), at.cafe(i, "mass_kg"));
    require_non_negative(c.length_m, at.cafe(i, "length_m"));
    require_non_negative(c.ready_s, at.cafe(i, "ready_s"));
    if (c.has_zone) {
      require(c.zone_min_m <= c.zone_max_m && zone_lo(sc, i) <= zone_hi(sc, i), at.cafe(i, "zone_m"),
              "the zone " + range(c.zone_min_m, c.zone_max_m) + " m must be an interval that meets the rig's travel range " +
                  range(rig.travel_min_m, rig.travel_max_m) + " m");
    }
    require(c.position_m >= rig.travel_min_m - kTol && c.position_m <= rig.travel_max_m + kTol,
            at.cafe(i, "position_m"),
            "start position " + fmt(c.position_m) + " m is outside the rig's travel range " +
                range(rig.travel_min_m, rig.travel_max_m) + " m");
    require(c.position_m >= zone_lo(sc, i) - kTol && c.position_m <= zone_hi(sc, i) + kTol, at.cafe(i, "position_m"),
            "start position " + fmt(c.position_m) + " m is outside the CAFE's zone " +
                range(zone_lo(sc, i), zone_hi(sc, i)) + " m");
  }
  for (int i = 0; i + 1 < n; ++i) {
    const CafeSpec &a = sc.cafes[i], &b = sc.cafes[i + 1];
    const double need = sc.required_distance_m(i, i + 1), have = b.position_m - a.position_m;
    require(have >= 0, at.cafe(i + 1, "position_m"),
            "CAFEs must be sorted left to right by start position: \"" + b.id + "\" at " + fmt(b.position_m) +
                " m follows \"" + a.id + "\" at " + fmt(a.position_m) + " m");
    require(have >= need - kTol, at.cafe(i + 1, "position_m"),
            "start positions overlap: CAFE \"" + b.id + "\" at " + fmt(b.position_m) + " m and \"" + a.id + "\" at " +
                fmt(a.position_m) + " m are " + fmt(have) + " m apart, bodies and min_gap need " + fmt(need) + " m");
  }
}

/// Field values and crews of every task.
void validate_task_fields(const Scenario& sc, const Paths& at) {
  const int n_cafes = static_cast<int>(sc.cafes.size());
  const int n_tasks = static_cast<int>(sc.tasks.size());
  std::map<std::string, int> seen;
  for (int ti = 0; ti < n_tasks; ++ti) {
    const TaskSpec& ts = sc.tasks[ti];
    auto field = [&at, ti](const char* name) { return [&at, ti, name] { return at.task(ti, name); }; };
    const auto crew = [&at, ti] { return at.crew(ti); };
    require(!ts.id.empty(), field("id"), "must not be empty");
    if (const auto it = seen.find(ts.id); it != seen.end()) {
      throw InputError(at.task(ti, "id"), "duplicate task id \"" + ts.id + "\" (also at " + at.task(it->second) + ")");
    }
    seen.emplace(ts.id, ti);
    require_finite(ts.position_m, [&] { return at.task(ti, at.position_key(ti)); });
    if (ts.kind == TaskKind::mirror) {
      require_positive(ts.from_separation_m, field("from_separation_m"));
      require_positive(ts.to_separation_m, field("to_separation_m"));
      require(ts.duration_s == 0, field("duration_s"), [&] {
        return "a mirror task has no dwell (its time is the move itself); got " + fmt(ts.duration_s);
      });
    } else {
      require_non_negative(ts.duration_s, field("duration_s"));
    }
    if (ts.kind == TaskKind::carry) {
      require_finite(ts.to_m, field("to_m"));
      require_non_negative(ts.place_duration_s, field("place_duration_s"));
    }
    require(ts.crew >= 1, crew, [&] { return "a task needs at least one CAFE, got " + std::to_string(ts.crew); });
    if (!ts.cafes.empty()) {
      require(static_cast<int>(ts.cafes.size()) == ts.crew, crew, [&] {
        return std::to_string(ts.cafes.size()) + " fixed members for a crew of " + std::to_string(ts.crew);
      });
      for (std::size_t m = 0; m < ts.cafes.size(); ++m) {
        require(ts.cafes[m] >= 0 && ts.cafes[m] < n_cafes, crew, [&] {
          return "member " + std::to_string(ts.cafes[m]) + " is not a CAFE index in [0, " + std::to_string(n_cafes) +
                 ")";
        });
        if (m > 0 && ts.cafes[m] != ts.cafes[m - 1] + 1) {
          require(ts.cafes[m] > ts.cafes[m - 1], crew, "fixed members must be listed left to right, once each");
          throw InputError(at.crew(ti),
                           "cooperative members must be neighbours on the line (CAFEs cannot pass each other), but \"" +
                               sc.cafes[ts.cafes[m - 1] + 1].id + "\" stands between \"" +
                               sc.cafes[ts.cafes[m - 1]].id + "\" and \"" + sc.cafes[ts.cafes[m]].id + "\"");
        }
      }
    }
    require(ts.crew <= n_cafes, crew, [&] {
      return "the task needs " + std::to_string(ts.crew) + " CAFEs but the scenario has only " +
             std::to_string(n_cafes);
    });
    if (ts.kind == TaskKind::mirror) {
      require(ts.crew == 2, crew, [&] {
        return "a mirror task needs exactly 2 CAFEs, got " + std::to_string(ts.crew) +
               (at.crew(ti) == at.task(ti) ? " (give \"cafes\": 2 or two ids)" : "");
      });
    } else if (ts.crew >= 2) {
      require_positive(ts.separation_m, field("separation_m"));
    } else {
      require_non_negative(ts.separation_m, field("separation_m"));
    }
    require_non_negative(ts.release_s, field("release_s"));
    if (ts.due_s) require_non_negative(*ts.due_s, field("due_s"));
    require_non_negative(ts.payload_kg, field("payload_kg"));
    for (std::size_t k = 0; k < ts.after.size(); ++k) {
      require(ts.after[k] >= 0 && ts.after[k] < n_tasks, [&] { return at.task(ti, "after[" + std::to_string(k) + "]"); },
              [&] { return "not a task index in [0, " + std::to_string(n_tasks) + ")"; });
    }
  }
}

/// Tasks in an order compatible with `after`; a cycle is an InputError.
std::vector<int> precedence_order(const Scenario& sc, const Paths& at) {
  const int n_tasks = static_cast<int>(sc.tasks.size());
  std::vector<int> topo;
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
          throw InputError(at.task(u, "after"), "cyclic precedence: " + chain);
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
  return topo;
}

/// Where each CAFE can be at all, given zones, travel and the other CAFEs' bodies; and
/// its zone within the travel range alone.
struct Reach {
  std::vector<double> lo, hi;
  std::vector<double> zone_lo, zone_hi;
};

Reach reach_of(const Scenario& sc) {
  const int n = static_cast<int>(sc.cafes.size());
  Reach r{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
  for (int i = 0; i < n; ++i) r.zone_lo[i] = zone_lo(sc, i), r.zone_hi[i] = zone_hi(sc, i);
  for (int i = 0; i < n; ++i) {
    r.lo[i] = zone_lo(sc, i);
    if (i > 0) r.lo[i] = std::max(r.lo[i], r.lo[i - 1] + sc.required_distance_m(i - 1, i));
  }
  for (int i = n - 1; i >= 0; --i) {
    r.hi[i] = zone_hi(sc, i);
    if (i + 1 < n) r.hi[i] = std::min(r.hi[i], r.hi[i + 1] - sc.required_distance_m(i, i + 1));
  }
  return r;
}

/// One task's timing on its own: earliest start and time in the task, s.
struct TaskBound {
  double own_start_s = 0;  ///< earliest start ignoring precedence
  double work_s = 0;       ///< time in the task
};

/// Geometry (travel, zones, separations, reach), drive capacity, loads and due time of
/// task `ti`.
TaskBound validate_task(const Scenario& sc, int ti, const Reach& reach, const Paths& at) {
  const Rig& rig = sc.rig;
  const TaskSpec& ts = sc.tasks[ti];
  const int n_cafes = static_cast<int>(sc.cafes.size());
  const double tmin = rig.travel_min_m, tmax = rig.travel_max_m;
  const double v_mps = rig.drive.speed_mps;
  const int k = ts.crew;
  // Member offsets at the (first) working position and, for carry / mirror, at the second.
  std::vector<double> off_a(k), off_b(k);
  const double pos_a = ts.position_m;
  const double pos_b = ts.kind == TaskKind::carry ? ts.to_m : ts.position_m;
  const std::string what_a = at.position_key(ti);
  const std::string what_b = ts.kind == TaskKind::carry ? "to_m" : what_a;
  for (int m = 0; m < k; ++m) {
    if (ts.kind == TaskKind::mirror) {
      off_a[m] = Scenario::member_offset_m(m, 2, ts.from_separation_m);
      off_b[m] = Scenario::member_offset_m(m, 2, ts.to_separation_m);
    } else {
      off_a[m] = off_b[m] = Scenario::member_offset_m(m, k, ts.separation_m);
    }
  }

  // the bare point(s) inside the travel range
  for (const auto& point : {std::pair{pos_a, &what_a}, std::pair{pos_b, &what_b}}) {
    const double p = point.first;
    const std::string* what = point.second;  // (named, not bound: lambdas capture it)
    require(p >= tmin - kTol && p <= tmax + kTol, [&] { return at.task(ti, *what); },
            [&] { return fmt(p) + " m is outside the rig's travel range " + range(tmin, tmax) + " m"; });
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
        require(sep >= best_need - kTol, at.task(ti, field),
                "separation " + fmt(sep) + " m is below what the CAFE bodies and min_gap need (" + fmt(best_need) +
                    " m between neighbouring centres)");
      }
    }
  }
  // crew span vs travel
  for (const auto& end : {std::tuple{pos_a, &off_a, &what_a}, std::tuple{pos_b, &off_b, &what_b}}) {
    if (k < 2) break;
    const double p = std::get<0>(end);
    const auto* off = std::get<1>(end);
    const std::string* field = std::get<2>(end);  // (named, not bound: lambdas capture it)
    const double lo = p + off->front(), hi = p + off->back();
    require(lo >= tmin - kTol && hi <= tmax + kTol, [&] { return at.task(ti, *field); }, [&] {
      return "the crew of " + std::to_string(k) + " spans " + range(lo, hi) +
             " m there, beyond the rig's travel range " + range(tmin, tmax) + " m";
    });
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
  const std::vector<double>&zlo = reach.zone_lo, &zhi = reach.zone_hi;
  bool in_zone = false, reachable = false;
  for (int w : windows) {
    in_zone = in_zone || fits(w, zlo, zhi);
    reachable = reachable || fits(w, reach.lo, reach.hi);
  }
  require(in_zone, [&] { return at.task(ti, what_a); }, [&] {
    std::string crew_text = ts.cafes.empty() ? (k == 1 ? "any CAFE" : "any " + std::to_string(k) + " neighbours")
                                             : "CAFE" + std::string(k > 1 ? "s" : "");
    if (!ts.cafes.empty()) {
      for (int c : ts.cafes) crew_text += " \"" + sc.cafes[c].id + "\" " + range(zlo[c], zhi[c]);
    }
    return "the task is outside every eligible zone: " + crew_text +
           (ts.kind == TaskKind::visit ? ""
                                       : " (" + what_a + " " + fmt(pos_a) + " m, " + what_b + " " + fmt(pos_b) + " m)");
  });
  if (!reachable) {
    std::ostringstream os;
    os << "task \"" << ts.id << "\": no eligible crew can reach " << fmt(pos_a) << " m";
    if (pos_b != pos_a) os << " and " << fmt(pos_b) << " m";
    os << " without passing another CAFE; reachable ranges:";
    for (int w : windows) {
      for (int m = 0; m < k; ++m) os << " \"" << sc.cafes[w + m].id << "\" " << range(reach.lo[w + m], reach.hi[w + m]);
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

  // loads: every CAFE that may do the task must hold its share of the payload (the
  // heaviest one is the hardest case)
  if (ts.payload_kg > 0) {
    int heaviest = -1;
    auto consider = [&](int c) {
      if (heaviest < 0 || sc.cafes[c].mass_kg > sc.cafes[heaviest].mass_kg) heaviest = c;
    };
    if (!ts.cafes.empty()) {
      for (int c : ts.cafes) consider(c);
    } else {
      for (int w : windows) {
        for (int m = 0; m < k; ++m) consider(w + m);
      }
    }
    if (heaviest >= 0) {
      check_cafe_load(rig, sc.cafes[heaviest].mass_kg, ts.payload_kg / k, at.cafe(heaviest, "mass_kg"),
                      at.task(ti, "payload_kg"));
    }
  }

  // earliest start and end of the task on its own
  auto arrival = [&](int c, double x) {  // earliest time CAFE c can stand at x (ignoring the others), s
    const CafeSpec& cs = sc.cafes[c];
    if (std::abs(cs.position_m - x) <= kTol) return cs.ready_s;
    return cs.ready_s + rig.clamp.engage_delay_s + std::abs(cs.position_m - x) / v_mps;
  };
  TaskBound b;
  b.own_start_s = std::numeric_limits<double>::infinity();
  for (int w : windows) {
    if (!fits(w, reach.lo, reach.hi)) continue;
    double s = ts.release_s;
    for (int m = 0; m < k; ++m) s = std::max(s, arrival(w + m, pos_a + off_a[m]));
    b.own_start_s = std::min(b.own_start_s, s);
  }
  switch (ts.kind) {
    case TaskKind::visit: b.work_s = ts.duration_s; break;
    case TaskKind::carry: b.work_s = ts.duration_s + std::abs(ts.to_m - ts.position_m) / v_mps + ts.place_duration_s; break;
    case TaskKind::mirror: b.work_s = 0.5 * std::abs(ts.to_separation_m - ts.from_separation_m) / v_mps; break;
  }
  if (ts.due_s) {
    const auto d = [&] { return at.task(ti, "due_s"); };
    require(*ts.due_s >= ts.release_s + b.work_s - kTol, d, [&] {
      return "due time " + fmt(*ts.due_s) + " s cannot be met: release " + fmt(ts.release_s) + " s + " +
             (ts.kind == TaskKind::visit ? "duration " : "task time ") + fmt(b.work_s) + " s = " +
             fmt(ts.release_s + b.work_s) + " s";
    });
    require(*ts.due_s >= b.own_start_s + b.work_s - kTol, d, [&] {
      return "due time " + fmt(*ts.due_s) + " s cannot be met: the nearest eligible crew can start at " +
             fmt(b.own_start_s) + " s at the earliest (travel at " + fmt(v_mps) + " m/s), so the task ends at " +
             fmt(b.own_start_s + b.work_s) + " s or later";
    });
  }
  return b;
}

/// Everything but the CAFEs (validate_cafes), which the tasks refer to.
void validate_tasks(const Scenario& sc, const Paths& at) {
  validate_task_fields(sc, at);
  const std::vector<int> topo = precedence_order(sc, at);
  const Reach reach = reach_of(sc);
  std::vector<TaskBound> bound(sc.tasks.size());
  for (std::size_t ti = 0; ti < sc.tasks.size(); ++ti) bound[ti] = validate_task(sc, static_cast<int>(ti), reach, at);

  // precedence chains against due times (needs the whole problem: Infeasible)
  std::vector<double> earliest_end(sc.tasks.size(), 0);
  for (int ti : topo) {  // topo lists every task after all it depends on
    double s = bound[ti].own_start_s;
    for (int j : sc.tasks[ti].after) s = std::max(s, earliest_end[j]);
    earliest_end[ti] = s + bound[ti].work_s;
    const TaskSpec& ts = sc.tasks[ti];
    if (ts.due_s && *ts.due_s < earliest_end[ti] - kTol) {
      throw Infeasible("task \"" + ts.id + "\" cannot meet its due time " + fmt(*ts.due_s) +
                       " s: the tasks it must follow end no earlier than " + fmt(s) + " s, so it ends at " +
                       fmt(earliest_end[ti]) + " s or later");
    }
  }
}

}  // namespace

void validate(const Scenario& scenario) {
  const Spelling canonical;
  const Paths at(scenario, canonical);
  validate_options(scenario, at);
  validate_cafes(scenario, at);
  validate_tasks(scenario, at);
}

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
  sc.rig = rig_from_inline_or_path(v.at("rig"), v.source());
  if (const auto o = v.find("options")) sc.options = read_options(*o);

  // CAFEs, sorted left to right (stable: equal positions keep their order and then fail
  // the overlap check)
  const JsonView cafes_view = v.at("cafes");
  cafes_view.expect_array();
  std::vector<CafeSpec> raw;
  for (const JsonView& c : cafes_view.items()) raw.push_back(read_cafe(c, sc.rig));
  Spelling spelling;
  spelling.cafe_index.resize(raw.size());
  std::iota(spelling.cafe_index.begin(), spelling.cafe_index.end(), 0);
  std::stable_sort(spelling.cafe_index.begin(), spelling.cafe_index.end(),
                   [&](int a, int b) { return raw[a].position_m < raw[b].position_m; });
  for (int i : spelling.cafe_index) sc.cafes.push_back(raw[i]);
  const Paths at(sc, spelling);
  validate_options(sc, at);
  validate_cafes(sc, at);  // before the tasks name them

  // tasks, then the ids their `after` lists name
  const JsonView tasks_view = v.at("tasks");
  tasks_view.expect_array();
  const std::vector<JsonView> task_items = tasks_view.items();
  std::vector<std::vector<std::pair<std::string, JsonView>>> after_ids(task_items.size());
  spelling.crew_key.resize(task_items.size());
  spelling.center_key.resize(task_items.size());
  for (std::size_t ti = 0; ti < task_items.size(); ++ti) {
    sc.tasks.push_back(read_task(task_items[ti], sc, after_ids[ti], spelling.crew_key[ti], spelling.center_key[ti]));
  }
  v.expect_all_read();  // every field is read: a misspelt key is reported before the checks that follow
  std::unordered_map<std::string, int> task_at;  // id → the first task with it (Scenario::task_index)
  for (std::size_t ti = 0; ti < sc.tasks.size(); ++ti) task_at.emplace(sc.tasks[ti].id, static_cast<int>(ti));
  for (std::size_t ti = 0; ti < sc.tasks.size(); ++ti) {
    std::set<int> seen;
    for (const auto& [name, x] : after_ids[ti]) {
      const auto found = task_at.find(name);
      const int j = found == task_at.end() ? -1 : found->second;
      if (j < 0) x.fail("unknown task \"" + name + "\" in after");
      if (seen.insert(j).second) sc.tasks[ti].after.push_back(j);
    }
  }
  validate_tasks(sc, at);
  return sc;
}

Scenario load_scenario_file(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  return scenario_from_json(JsonView(doc, path));
}

}  // namespace cafes
