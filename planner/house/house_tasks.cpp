// Loading a house task list (`cafes.house-tasks/1`) with its design and greenhouse.
#include "cafes/planner/house/house_tasks.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/planner/design/report.hpp"
#include "cafes/planner/house/limits.hpp"

namespace cafes {

namespace {

/// A document given inline (an object) or by a path relative to the including file.
template <class Loaded>
Loaded inline_or_file(const JsonView& view, const std::string& including_file, Loaded (*from_json)(const JsonView&),
                      const char* what) {
  if (!view.is_string()) {
    view.require(view.is_object(), std::string("expected a ") + what + " object or the path of a " + what + " file");
    return from_json(view);
  }
  std::filesystem::path p(view.string());
  if (p.is_relative() && including_file != "-" && !including_file.empty()) {
    p = std::filesystem::path(including_file).parent_path() / p;
  }
  nlohmann::json doc;
  try {
    doc = read_json_file(p.string());
  } catch (const InputError& e) {
    throw InputError(view.where(), std::string(what) + " file \"" + p.string() + "\": " + e.reason());
  }
  return from_json(JsonView(doc, p.string()));
}

/// The design must be feasible and made for this greenhouse.
void check_design(const JsonView& v, const Greenhouse& g, const DesignResult& d) {
  const JsonView dv = v.at("design");
  const auto where = [&](const std::string& sub) { return dv.is_object() ? dv.where() + sub : dv.where(); };
  if (!d.feasible) throw InputError(where(".status"), "the design is infeasible: it has no lines to plan");
  if (!d.name.empty() && d.name != g.name) {
    throw InputError(where(".greenhouse"), "the design was made for greenhouse \"" + d.name +
                                               "\", the task list's greenhouse is \"" + g.name + "\"");
  }
  if (d.lines.empty()) throw InputError(where(".lines"), "the design has no lines");
  design_limits::check(static_cast<double>(d.lines.size()), design_limits::max_lines, "lines", "lines",
                       where(".lines"));
  const double lo = g.cafe.length_m / 2, hi = g.length_m - g.cafe.length_m / 2;
  const double fit = std::floor((hi - lo) / (g.cafe.length_m + g.limits.min_gap_m) + 1e-9) + 1;
  const std::vector<LineBan> bans = line_bans(g);
  for (std::size_t i = 0; i < d.lines.size(); ++i) {
    const LineDesign& l = d.lines[i];
    const std::string at = where(".lines[" + std::to_string(i) + "]");
    if (!(l.y_m >= 0 && l.y_m <= g.width_m)) {
      throw InputError(at + ".y_m", "line at y = " + fmt(l.y_m) + " m lies outside the house [0, " + fmt(g.width_m) + "]");
    }
    if (const LineBan* b = crossed_ban(bans, l.y_m)) {
      throw InputError(at + ".y_m", "line at y = " + fmt(l.y_m) + " m " + describe_crossing(*b));
    }
    if (l.cafes < 1 || l.cafes > fit) {
      throw InputError(at + ".cafes", std::to_string(l.cafes) + " CAFEs: a line of the house holds 1 to " + fmt(fit));
    }
    for (std::size_t k = 0; k < l.supports_m.size(); ++k) {
      const double s = l.supports_m[k];
      if (!(s > 0 && s < g.length_m) || (k > 0 && s <= l.supports_m[k - 1])) {
        throw InputError(at + ".supports_m[" + std::to_string(k) + "]",
                         "supports must be strictly increasing inside the span (0, " + fmt(g.length_m) + "), got " +
                             fmt(s));
      }
    }
  }
}

/// The task's fields, each checked on its own.
HouseTask task_from_json(const JsonView& t, const Greenhouse& g) {
  t.expect_object();
  HouseTask task;
  task.id = t.at("id").nonempty_string();
  task.x_m = t.at("x_m").number_in(0, g.length_m);
  task.y_m = t.at("y_m").number_in(0, g.width_m);
  task.duration_s = t.at("duration_s").number_in(0, 86400);
  if (const auto c = t.find("crew")) task.crew = static_cast<int>(c->integer(1, 1000));
  if (const auto s = t.find("separation_m")) task.separation_m = s->positive();
  task.payload_kg = t.non_negative_or("payload_kg", 0.0);
  task.release_s = t.non_negative_or("release_s", 0.0);
  if (const auto d = t.find("due_s")) task.due_s = d->non_negative();
  return task;
}

/// What the task's fields say together, and what the house can do.
void check_task(const JsonView& t, const HouseTask& task, const Greenhouse& g) {
  const double pitch = g.cafe.length_m + g.limits.min_gap_m;
  if (task.crew > 1) {
    t.at("separation_m").require(task.separation_m >= pitch - 1e-9,
                                 "separation " + fmt(task.separation_m) + " m is below what the CAFE bodies and " +
                                     "min_gap need (" + fmt(pitch) + " m between neighbouring centres)");
  } else if (t.find("separation_m")) {
    t.at("separation_m").fail("only a cooperative task (crew > 1) has a separation");
  }
  if (task.due_s) {
    t.at("due_s").require(*task.due_s >= task.release_s + task.duration_s,
                          "due time " + fmt(*task.due_s) + " s cannot be met: release " + fmt(task.release_s) +
                              " s + duration " + fmt(task.duration_s) + " s = " +
                              fmt(task.release_s + task.duration_s) + " s");
  }
  if (task.payload_kg > 0) {
    const JsonView p = t.at("payload_kg");
    const double share = task.payload_kg / task.crew;
    p.require(share <= g.cafe.payload_kg * (1 + 1e-12),
              "each of the " + std::to_string(task.crew) + " CAFE(s) would carry " + fmt(share) +
                  " kg, but the lines were designed for at most " + fmt(g.cafe.payload_kg) +
                  " kg per CAFE (the greenhouse's cafe.payload_kg): their sag limit does not hold beyond it");
    const HoldingCheck h = clamp_holding(line_rig(g, 1, {}), g.cafe.mass_kg, share);
    p.require(h.holds(), "the clamp cannot hold a CAFE carrying its share " + fmt(share) + " kg: holding force " +
                             fmt(h.holding_force_N) + " N < required " + fmt(h.required_force_N) + " N");
  }
}

}  // namespace

HouseTasks house_tasks_from_json(const JsonView& v) {
  v.expect_format("cafes.house-tasks/1");
  HouseTasks h;
  h.source = v.source();
  h.name = v.string_or("name", "");
  if (h.name.empty() && !h.source.empty() && h.source != "-") h.name = std::filesystem::path(h.source).stem().string();
  v.accept({"description"});
  h.greenhouse = inline_or_file(v.at("greenhouse"), v.source(), &greenhouse_from_json, "greenhouse");
  h.design = inline_or_file(v.at("design"), v.source(), &design_from_json, "design");
  if (const auto o = v.find("options")) {
    o->expect_object();
    if (const auto tl = o->find("time_limit_s")) h.options.time_limit_s = tl->number_in(1e-3, house_limits::max_time_limit_s);
    if (const auto e = o->find("effort")) h.options.effort = e->number_in(0, house_limits::max_effort);
    if (const auto s = o->find("seed")) h.options.seed = static_cast<std::uint64_t>(s->integer(0, 9007199254740991LL));
  }
  const JsonView tasks = v.at("tasks");
  tasks.expect_array();
  house_limits::check(static_cast<double>(tasks.size()), house_limits::max_tasks, "tasks", "tasks", tasks.where());
  for (const JsonView& t : tasks.items()) h.tasks.push_back(task_from_json(t, h.greenhouse));
  // Every key read: a misspelt optional key is reported as such, not through the default
  // it left in place; then the checks across fields.
  v.expect_all_read();
  check_design(v, h.greenhouse, h.design);
  std::map<std::string, std::string> seen;
  for (std::size_t i = 0; i < h.tasks.size(); ++i) {
    const JsonView t = tasks.at(i);
    check_task(t, h.tasks[i], h.greenhouse);
    const auto [it, fresh] = seen.emplace(h.tasks[i].id, t.path());
    if (!fresh) t.at("id").fail("duplicate task id \"" + h.tasks[i].id + "\" (also at " + it->second + ")");
  }
  return h;
}

HouseTasks load_house_tasks_file(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  return house_tasks_from_json(JsonView(doc, path));
}

}  // namespace cafes
