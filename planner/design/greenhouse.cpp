#include "cafes/planner/design/greenhouse.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cafes/core/json_view.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/planner/design/coverage.hpp"
#include "cafes/core/format.hpp"
#include "cafes/planner/design/limits.hpp"

namespace cafes {

const char* to_string(Placement placement) { return placement == Placement::even ? "even" : "worst"; }

const char* to_string(Blocks blocks) { return blocks == Blocks::line ? "line" : "work"; }

std::vector<LineBan> line_bans(const Greenhouse& g) {
  std::vector<LineBan> bands;
  for (const Obstacle& o : g.obstacles) {
    if (o.blocks != Blocks::line) continue;
    LineBan b{o.vertices_m.front().second, o.vertices_m.front().second, {o.id}};
    for (const auto& [x, y] : o.vertices_m) b.lo_m = std::min(b.lo_m, y), b.hi_m = std::max(b.hi_m, y);
    b.lo_m -= g.limits.min_gap_m;
    b.hi_m += g.limits.min_gap_m;
    bands.push_back(std::move(b));
  }
  std::sort(bands.begin(), bands.end(), [](const LineBan& a, const LineBan& b) { return a.lo_m < b.lo_m; });
  std::vector<LineBan> merged;
  for (LineBan& b : bands) {
    if (!merged.empty() && b.lo_m < merged.back().hi_m) {  // open bands that overlap
      merged.back().hi_m = std::max(merged.back().hi_m, b.hi_m);
      merged.back().obstacles.insert(merged.back().obstacles.end(), b.obstacles.begin(), b.obstacles.end());
    } else {
      merged.push_back(std::move(b));
    }
  }
  return merged;
}

const LineBan* crossed_ban(const std::vector<LineBan>& bans, double y_m) {
  for (const LineBan& b : bans) {
    if (b.lo_m < y_m && y_m < b.hi_m) return &b;
  }
  return nullptr;
}

std::string describe_crossing(const LineBan& ban) {
  std::string ids;
  for (const std::string& id : ban.obstacles) ids += (ids.empty() ? "" : ", ") + id;
  return "crosses the " + std::string(ban.obstacles.size() > 1 ? "obstacles " : "obstacle ") + ids +
         " that no line may cross (blocks: line; lines keep out of y " + fmt(ban.lo_m) + " to " + fmt(ban.hi_m) +
         " m, its extent widened by limits.min_gap_m)";
}

namespace {

/// `vertices`: the vertices of the polygons read so far (bounded by a work limit).
PlanPolygon polygon_from_json(const JsonView& v, double length_m, double width_m, const std::string& kind,
                              std::size_t& vertices) {
  v.expect_object();
  PlanPolygon p;
  p.id = v.at("id").nonempty_string();
  const JsonView poly = v.at("polygon_m");
  poly.expect_array();
  poly.require(poly.size() >= 3, "a polygon needs at least 3 vertices, got " + std::to_string(poly.size()));
  vertices += poly.size();
  design_limits::check(static_cast<double>(vertices), design_limits::max_vertices, "vertices",
                       "polygon vertices (beds and obstacles)", poly.where());
  for (const JsonView& vertex : poly.items()) {
    vertex.require(vertex.is_array() && vertex.size() == 2, "expected a vertex [x, y] in metres, got " +
                                                                 describe(vertex.json()));
    const double x = vertex.at(0).number();
    const double y = vertex.at(1).number();
    vertex.require(x >= 0 && x <= length_m && y >= 0 && y <= width_m,
                   "vertex " + describe(vertex.json()) + " lies outside the house [0, " + fmt(length_m) +
                       "] x [0, " + fmt(width_m) + "]");
    p.vertices_m.emplace_back(x, y);
  }
  // Drop a repeated closing vertex.
  if (p.vertices_m.size() > 3 && p.vertices_m.front() == p.vertices_m.back()) p.vertices_m.pop_back();
  for (std::size_t i = 0; i < p.vertices_m.size(); ++i) {
    if (p.vertices_m[i] == p.vertices_m[(i + 1) % p.vertices_m.size()]) {
      poly.at(i).fail("repeated vertex " + describe(poly.at(i).json()));
    }
  }
  const double area = signed_area_m2(p.vertices_m);
  poly.require(std::abs(area) > 1e-9, "the " + kind + " polygon has zero area");
  poly.require(is_simple_polygon(p.vertices_m), "the " + kind + " polygon intersects itself");
  if (area < 0) std::reverse(p.vertices_m.begin(), p.vertices_m.end());
  return p;
}

std::vector<PlanPolygon> polygons_from_json(const JsonView& v, double length_m, double width_m,
                                            const std::string& kind, std::set<std::string>& ids,
                                            std::size_t& vertices) {
  std::vector<PlanPolygon> out;
  for (const JsonView& item : v.items()) {
    out.push_back(polygon_from_json(item, length_m, width_m, kind, vertices));
    if (!ids.insert(out.back().id).second) item.at("id").fail("duplicate id \"" + out.back().id + "\"");
  }
  return out;
}

}  // namespace

Greenhouse greenhouse_from_json(const JsonView& v) {
  v.expect_format("cafes.greenhouse/1");
  Greenhouse g;
  g.name = v.string_or("name", "");
  g.source = v.source();
  g.length_m = v.positive("length_m");
  g.width_m = v.positive("width_m");
  v.plausible("length_m", {1, 5000, "m"});
  v.plausible("width_m", {0.5, 5000, "m"});
  design_limits::check(g.length_m, design_limits::max_length_m, "length_m", "m", v.at("length_m").where());
  design_limits::check(g.width_m, design_limits::max_width_m, "width_m", "m", v.at("width_m").where());

  std::set<std::string> ids;
  const JsonView beds = v.at("beds");
  beds.expect_array();
  beds.require(beds.size() >= 1, "at least one bed is needed");
  std::size_t vertices = 0;
  g.beds = polygons_from_json(beds, g.length_m, g.width_m, "bed", ids, vertices);
  if (const auto obs = v.find("obstacles")) {
    const std::vector<PlanPolygon> polygons = polygons_from_json(*obs, g.length_m, g.width_m, "obstacle", ids, vertices);
    for (std::size_t i = 0; i < polygons.size(); ++i) {
      Obstacle o{polygons[i]};
      if (const auto b = obs->at(i).find("blocks")) {
        const std::string s = b->string();
        b->require(s == "work" || s == "line", "must be \"work\" (not worked, a line may pass over it) or \"line\" "
                                               "(no line may cross it), got \"" + s + "\"");
        o.blocks = s == "line" ? Blocks::line : Blocks::work;
      }
      g.obstacles.push_back(std::move(o));
    }
  }

  const JsonView posts = v.at("posts_x_m");
  const auto post_items = posts.items();
  design_limits::check(static_cast<double>(post_items.size()), design_limits::max_posts, "posts", "posts", posts.where());
  for (std::size_t i = 0; i < post_items.size(); ++i) {
    const double x = post_items[i].number();
    post_items[i].require(x >= 0 && x <= g.length_m,
                          "post must lie in [0, " + fmt(g.length_m) + "], got " + describe(post_items[i].json()));
    post_items[i].require(g.posts_x_m.empty() || x > g.posts_x_m.back(),
                          "posts must be strictly increasing, got " + describe(post_items[i].json()) + " after " +
                              fmt(g.posts_x_m.empty() ? 0.0 : g.posts_x_m.back()));
    g.posts_x_m.push_back(x);
  }

  {
    const JsonView c = v.at("cafe");
    c.expect_object();
    g.cafe.mass_kg = c.positive("mass_kg");
    g.cafe.length_m = c.positive("length_m");
    g.cafe.reach_m = c.positive("reach_m");
    g.cafe.cost = c.non_negative("cost");
    g.cafe.payload_kg = c.non_negative_or("payload_kg", 0.0);
    c.plausible("mass_kg", {0.05, 100, "kg"});
    c.plausible("reach_m", {0.05, 20, "m"});
    c.plausible("payload_kg", {0, 1000, "kg"});
    c.at("length_m").require(g.cafe.length_m < g.length_m, "a CAFE longer than the house cannot fit");
  }
  {
    const JsonView c = v.at("cable");
    c.expect_object();
    g.cable.count = static_cast<int>(c.at("count").integer(1, 1000));
    g.cable.EA_N = c.positive("EA_N");
    g.cable.mass_per_m_kg = c.non_negative("mass_per_m_kg");
    g.cable.breaking_load_N = c.positive("breaking_load_N");
    g.cable.cost_per_m = c.non_negative("cost_per_m");
    c.plausible("EA_N", {100, 1e9, "N"});
    c.plausible("mass_per_m_kg", {0, 10, "kg/m"});
    c.plausible("breaking_load_N", {10, 1e7, "N"});
  }
  {
    const JsonView d = v.at("drive");
    d.expect_object();
    g.speed_mps = d.positive("speed_mps");
    d.plausible("speed_mps", {1e-3, 10, "m/s"});
  }
  if (const auto c = v.find("clamp")) {
    c->expect_object();
    g.switch_time_s = c->non_negative_or("switch_time_s", g.switch_time_s);
    g.cam_radius_m = c->positive_or("cam_radius_m", g.cam_radius_m);
    g.pad_modulus_Pa = c->positive_or("pad_modulus_Pa", g.pad_modulus_Pa);
    g.pad_deformation_m = c->positive_or("pad_deformation_m", g.pad_deformation_m);
    g.friction = c->positive_or("friction", g.friction);
    if (const auto f = c->find("friction")) f->require(g.friction <= 2.0, "friction coefficient above 2 is not physical");
    g.accel_time_s = c->positive_or("accel_time_s", g.accel_time_s);
  }
  {
    const JsonView w = v.at("work");
    w.expect_object();
    g.work.tasks_per_m2_per_day = w.non_negative("tasks_per_m2_per_day");
    design_limits::check(g.work.tasks_per_m2_per_day, design_limits::max_tasks_per_m2_per_day, "tasks_per_m2_per_day",
                         "tasks per m2 per day", w.at("tasks_per_m2_per_day").where());
    g.work.task_duration_s = w.non_negative("task_duration_s");
    w.at("task_duration_s").require(g.work.task_duration_s <= 86400, "a task longer than a day (86400 s)");
    g.work.shift_s = w.positive("shift_s");
    w.at("shift_s").require(g.work.shift_s <= 86400, "a shift longer than a day (86400 s)");
  }
  {
    const JsonView l = v.at("limits");
    l.expect_object();
    g.limits.max_sag_m = l.positive("max_sag_m");
    l.plausible("max_sag_m", {1e-4, 1, "m"});
    g.limits.safety_factor = l.positive("safety_factor");
    l.at("safety_factor").require(g.limits.safety_factor >= 1, "a safety factor below 1 allows loads above breaking");
    g.limits.max_anchor_load_N = l.positive("max_anchor_load_N");
    g.limits.min_gap_m = l.non_negative_or("min_gap_m", 0.0);
  }
  {
    const JsonView c = v.at("costs");
    c.expect_object();
    g.costs.support = c.non_negative("support");
    g.costs.anchor_per_kN = c.non_negative("anchor_per_kN");
    g.costs.line_fixed = c.non_negative("line_fixed");
  }
  if (const auto o = v.find("options")) {
    o->expect_object();
    if (const auto p = o->find("placement")) {
      const std::string s = p->string();
      if (s == "worst") {
        g.placement = Placement::worst;
      } else if (s == "even") {
        g.placement = Placement::even;
      } else {
        p->fail("must be \"worst\" or \"even\", got \"" + s + "\"");
      }
    }
    if (const auto ly = o->find("lines_y_m")) {
      const auto items = ly->items();
      ly->require(!items.empty(), "give at least one line position or leave the field out");
      design_limits::check(static_cast<double>(items.size()), design_limits::max_lines, "lines", "lines", ly->where());
      const std::vector<LineBan> bans = line_bans(g);
      for (const JsonView& item : items) {
        const double y = item.number();
        item.require(y >= 0 && y <= g.width_m, "line must lie across the house [0, " + fmt(g.width_m) + "], got " +
                                                   describe(item.json()));
        item.require(g.lines_y_m.empty() || y > g.lines_y_m.back(), "line positions must be strictly increasing");
        if (const LineBan* b = crossed_ban(bans, y)) item.fail("a line at y = " + fmt(y) + " m " + describe_crossing(*b));
        g.lines_y_m.push_back(y);
      }
    }
    if (const auto c = o->find("cafes_per_line")) {
      g.cafes_per_line = static_cast<int>(c->integer(1, 100000));
      design_limits::check(*g.cafes_per_line, design_limits::max_cafes_per_line, "cafes_per_line", "CAFEs", c->where());
    }
    if (const auto m = o->find("max_extra_cafes")) g.max_extra_cafes = static_cast<int>(m->integer(0, 1000));
    if (const auto s = o->find("seed")) g.seed = static_cast<std::uint64_t>(s->integer(0, 9007199254740991LL));
  }
  v.expect_all_read();
  // The load every command checks (check_cafe_load): the clamp must hold the CAFE with its
  // payload at clamp-on even on a level cable, the best case any design can give it.
  Rig level;
  level.where = v.where();
  apply_cafe_hardware(g, level);
  level.clamp.check_holding = true;
  check_cafe_load(level, g.cafe.mass_kg, g.cafe.payload_kg, v.at("cafe").where() + ".mass_kg",
                  v.at("cafe").where() + ".payload_kg");
  return g;
}

Rig line_rig(const Greenhouse& g, double pretension_N, const std::vector<double>& supports_m) {
  Rig r;
  r.name = g.name;
  r.span_m = g.length_m;
  r.travel_min_m = g.cafe.length_m / 2;
  r.travel_max_m = g.length_m - g.cafe.length_m / 2;
  r.min_gap_m = g.limits.min_gap_m;
  r.supports_m = supports_m;
  apply_cafe_hardware(g, r);
  r.clamp.switch_time_s = g.switch_time_s;
  r.cables.count = g.cable.count;
  r.cables.pretension_N = pretension_N;
  r.cables.EA_N = g.cable.EA_N;
  r.cables.mass_per_m_kg = g.cable.mass_per_m_kg;
  r.cables.breaking_load_N = g.cable.breaking_load_N;
  r.sag_model = SagModel::elastic;
  return r;
}

void apply_cafe_hardware(const Greenhouse& g, Rig& rig) {
  rig.drive.speed_mps = g.speed_mps;
  rig.clamp.cam_radius_m = g.cam_radius_m;
  rig.clamp.pad_modulus_Pa = g.pad_modulus_Pa;
  rig.clamp.pad_deformation_m = g.pad_deformation_m;
  rig.clamp.friction = g.friction;
  rig.clamp.accel_time_s = g.accel_time_s;
}

Greenhouse load_greenhouse_file(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  return greenhouse_from_json(JsonView(doc, path));
}

}  // namespace cafes
