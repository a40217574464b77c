// The charts' promises, read back from the SVG they write: labels never overlap and
// stay inside their plot, label text has WCAG contrast >= 4.5:1 on its chip, nothing is
// drawn past a frame, every legend entry is there; plus the shared helpers (contrast,
// nice axes, label placement, clipping) against independent checks.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <regex>
#include <set>

#include "cafes/core/splitmix64.hpp"
#include "cafes/core/format.hpp"
#include "cafes/core/svg.hpp"
#include "cafes/models/clamp_force.hpp"
#include "cafes/models/rig.hpp"
#include "cafes/models/sag.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/space_time_svg.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/random_instances.hpp"
#include "tests/support/schedule_fixture.hpp"
#include "tests/support/svg_check.hpp"

using namespace cafes;
using cafes::test::SvgBox;
using cafes::test::SvgDoc;

namespace {

bool contains(const std::vector<std::string>& texts, const std::string& needle) {
  return std::any_of(texts.begin(), texts.end(), [&](const std::string& t) { return t.find(needle) != std::string::npos; });
}

/// The promises every chart keeps: labels pairwise disjoint, each inside one of the
/// frames or entirely outside all of them (axis lanes), each readable on its chip.
void check_labels(const SvgDoc& doc) {
  const auto labels = cafes::test::svg_labels(doc);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    INFO("label '" << labels[i].text << "' ink " << labels[i].ink << " on " << labels[i].fill);
    CHECK(cafes::test::wcag_contrast(labels[i].ink, labels[i].fill) >= 4.5);
    for (std::size_t j = i + 1; j < labels.size(); ++j) {
      INFO("and label '" << labels[j].text << "'");
      CHECK_FALSE(labels[i].chip.overlaps(labels[j].chip));
    }
  }
}

/// Every element inside groups of class `cls` lies inside `frame`.
void check_inside(const SvgDoc& doc, const std::string& cls, const SvgBox& frame) {
  std::size_t checked = 0;
  for (const auto& e : doc.elements) {
    if (!e.in(cls) || e.name == "title") continue;
    for (const auto& [x, y] : SvgDoc::points(e)) {
      INFO("<" << e.name << "> point (" << x << ", " << y << ") in " << cls);
      CHECK(frame.contains(x, y));
      ++checked;
    }
  }
  CHECK(checked > 0);
}

/// The shared checks of a space–time diagram; returns the document for more.
SvgDoc check_space_time(const Scenario& sc, const Schedule& s, std::size_t* bytes = nullptr) {
  const std::string text = space_time_svg(sc, s);
  if (bytes) *bytes = text.size();
  const SvgDoc doc = cafes::test::parse_svg(text);
  const auto frames = doc.frames();
  REQUIRE(frames.size() == 1);
  const SvgBox fr = frames[0];
  check_inside(doc, "plot", fr);
  check_labels(doc);
  for (const auto& l : cafes::test::svg_labels(doc)) {
    CHECK(fr.contains(l.chip.x0, l.chip.y0));
    CHECK(fr.contains(l.chip.x1, l.chip.y1));
  }
  // Legend: every CAFE (up to 16), every clamp state, dwells, travel range, makespan,
  // and the line's features the scenario has.
  const auto legend = doc.texts_in("legend");
  std::size_t listed = 0;
  while (listed < s.cafes.size() && contains(legend, s.cafes[listed].id + " (")) ++listed;
  CHECK(listed >= std::min<std::size_t>(4, s.cafes.size()));
  if (listed < s.cafes.size()) CHECK(contains(legend, "and " + std::to_string(s.cafes.size() - listed) + " more"));
  const double height = std::stod(text.substr(text.find("height=\"") + 8));
  for (const auto& e : doc.elements) {
    if (!e.in("legend")) continue;
    for (const auto& [x, y] : SvgDoc::points(e)) CHECK(y <= height);
  }
  for (const char* entry : {"upper strand (+v)", "lower strand (−v)", "stationary cable", "clamp switch", "dwell",
                            "travel range", "makespan"}) {
    CHECK(contains(legend, entry));
  }
  CHECK(contains(legend, "support") == !sc.rig.supports_m.empty());
  std::set<std::pair<double, double>> zones;
  for (const CafeSpec& c : sc.cafes) {
    if (c.has_zone) zones.insert({c.zone_min_m, c.zone_max_m});
  }
  std::size_t zone_entries = 0;
  for (const auto& t : legend) zone_entries += t.rfind("zone of ", 0) == 0 ? 1 : 0;
  CHECK((zone_entries == zones.size() || (zone_entries == 0 && contains(legend, "zones of the CAFEs"))));
  bool carry = false, mirror = false;
  for (const TaskSpec& t : sc.tasks) carry = carry || t.kind == TaskKind::carry, mirror = mirror || t.kind == TaskKind::mirror;
  CHECK(contains(legend, "carry: pick") == carry);
  CHECK(contains(legend, "mirror move") == mirror);
  // Supports: one line each across the whole frame, in position order (y up).
  std::vector<double> ys;
  for (const auto& e : doc.elements) {
    if (e.name != "line" || !e.in("supports")) continue;
    CHECK(e.num("x1") == Approx(fr.x0).margin(0.1));
    CHECK(e.num("x2") == Approx(fr.x1).margin(0.1));
    CHECK(e.num("y1") == e.num("y2"));
    ys.push_back(e.num("y1"));
  }
  CHECK(ys.size() == sc.rig.supports_m.size());
  CHECK(std::is_sorted(ys.rbegin(), ys.rend()));
  // The subtitle counts the labels it shows.
  std::size_t shown = cafes::test::svg_labels(doc).size(), of = 0;
  std::smatch m;
  for (const auto& t : doc.texts()) {
    static const std::regex counted("; ([0-9]+) of ([0-9]+) task labels shown");
    if (std::regex_search(t, m, counted)) {
      CHECK(std::stoul(m[1]) == shown);
      of = std::stoul(m[2]);
    }
  }
  if (of == 0) {  // all shown: every task and phase named (crew members may each show it)
    std::set<std::string> names;
    for (const auto& l : cafes::test::svg_labels(doc)) names.insert(l.text);
    std::set<std::string> keys;
    for (const auto& c : s.cafes) {
      for (const auto& e : c.tasks) keys.insert(e.task + "/" + e.phase);
    }
    std::set<std::string> mirrors;
    for (const auto& t : sc.tasks) {
      if (t.kind == TaskKind::mirror) mirrors.insert(t.id);
    }
    std::size_t want = 0;
    for (const auto& k : keys) want += mirrors.count(k.substr(0, k.find('/'))) ? 0 : 1;
    CHECK(names.size() == want + mirrors.size());
  }
  return doc;
}

Schedule planned(const std::string& scenario_path, Scenario& sc) {
  sc = load_scenario_file(cafes::test::source_path(scenario_path));
  PlanOptions o;
  o.time_limit_s = 30;  // a safety stop: the work budget decides
  o.seed = sc.options.seed;
  return build_schedule(sc, plan(sc, o));
}

}  // namespace

// ---- the shared helpers -------------------------------------------------------------

TEST_CASE("WCAG contrast and readable colours", "[svg]") {
  using svg::contrast_ratio;
  using svg::parse_colour;
  CHECK(contrast_ratio(parse_colour("#000000"), parse_colour("#ffffff")) == Approx(21.0));
  CHECK(contrast_ratio(parse_colour("#777777"), parse_colour("white")) == Approx(4.48).margin(0.01));
  CHECK(contrast_ratio(parse_colour("#fff"), parse_colour("#ffffff")) == Approx(1.0));
  CHECK_THROWS(parse_colour("hsl(1, 2%, 3%)"));
  SplitMix64 g{7};
  for (int k = 0; k < 200; ++k) {
    const std::string a = svg::to_hex({g.uniform(0, 1), g.uniform(0, 1), g.uniform(0, 1)});
    const std::string b = svg::to_hex({g.uniform(0, 1), g.uniform(0, 1), g.uniform(0, 1)});
    CHECK(contrast_ratio(parse_colour(a), parse_colour(b)) == Approx(cafes::test::wcag_contrast(a, b)).epsilon(1e-12));
    // Text in colour a stays a's when it already reads on b, and always reads after.
    const std::string ink = svg::readable_on(a, b);
    CHECK(cafes::test::wcag_contrast(ink, b) >= 4.5);
    if (cafes::test::wcag_contrast(a, b) >= 4.5) CHECK(ink == a);
  }
  // Every series colour, on white and on its own 45 % tint (a dwell bar).
  for (std::size_t i = 0; i < 64; ++i) {
    const std::string c = svg::colour(i);
    const std::string tint = svg::to_hex(svg::mix(parse_colour(c), {1, 1, 1}, 0.45));
    CHECK(cafes::test::wcag_contrast(svg::readable_on(c, "#ffffff"), "#ffffff") >= 4.5);
    CHECK(cafes::test::wcag_contrast(svg::readable_on(c, tint), tint) >= 4.5);
  }
}

TEST_CASE("nice axes cover the data with round, distinct ticks", "[svg]") {
  SplitMix64 g{11};
  for (int k = 0; k < 500; ++k) {
    const double scale = std::pow(10.0, g.uniform(-4, 5));
    const double lo = g.uniform(-1, 1) * scale, hi = lo + g.uniform(1e-3, 3) * scale;
    const int count = 4 + static_cast<int>(g.below(7));
    const svg::Axis a = svg::nice_axis(lo, hi, count, 0.05);
    INFO("range " << lo << " .. " << hi << ", count " << count);
    CHECK(a.lo <= lo);
    CHECK(a.hi >= hi);
    const double m = a.step / std::pow(10.0, std::floor(std::log10(a.step) + 1e-12));
    CHECK((std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 2.5) < 1e-9 || std::abs(m - 5) < 1e-9));
    REQUIRE(a.ticks.size() >= 2);
    CHECK(static_cast<int>(a.ticks.size()) <= 2 * count + 2);
    std::set<std::string> texts;
    for (std::size_t i = 0; i < a.ticks.size(); ++i) {
      CHECK(a.ticks[i] >= a.lo - 1e-9 * a.step);
      CHECK(a.ticks[i] <= a.hi + 1e-9 * a.step);
      if (i > 0) CHECK(a.ticks[i] - a.ticks[i - 1] == Approx(a.step).epsilon(1e-9));
      texts.insert(a.label(a.ticks[i]));
    }
    CHECK(texts.size() == a.ticks.size());
  }
  CHECK(svg::nice_axis(0, 683.1, 8).label(100) == "100");
  CHECK(svg::nice_axis(0, 1.3, 6).label(0.25) == "0.25");
  CHECK(svg::nice_axis(0, 1.3, 6).label(0.5) == "0.50");
}

TEST_CASE("the label placer never overlaps labels, obstacles or the area's edge", "[svg]") {
  const int instances = cafes::test::random_instances(40);
  for (int seed = 1; seed <= instances; ++seed) {
    SplitMix64 g{static_cast<std::uint64_t>(seed)};
    const svg::Box area{10, 10, 410, 310};
    svg::LabelPlacer placer(area, 8 + g.uniform(0, 60));
    std::vector<svg::Box> obstacles, placed;
    std::vector<std::array<double, 5>> segments;
    for (int k = 0; k < 30; ++k) {
      const double x = g.uniform(0, 420), y = g.uniform(0, 320);
      obstacles.push_back({x, y, x + g.uniform(0, 40), y + g.uniform(0, 20)});
      placer.add_box(obstacles.back());
      segments.push_back({g.uniform(0, 420), g.uniform(0, 320), g.uniform(0, 420), g.uniform(0, 320), g.uniform(0.5, 2)});
      placer.add_segment(segments.back()[0], segments.back()[1], segments.back()[2], segments.back()[3], segments.back()[4]);
    }
    for (int k = 0; k < 300; ++k) {
      std::vector<svg::Box> cands;
      for (int c = 0; c < 4; ++c) {
        const double x = g.uniform(0, 420), y = g.uniform(0, 320);
        cands.push_back({x, y, x + g.uniform(5, 50), y + g.uniform(5, 14)});
      }
      if (const auto i = placer.place(cands)) placed.push_back(cands[*i]);
    }
    REQUIRE(placed.size() > 5);
    for (std::size_t i = 0; i < placed.size(); ++i) {
      const svg::Box& b = placed[i];
      CHECK(area.contains(b));
      for (std::size_t j = i + 1; j < placed.size(); ++j) CHECK_FALSE(b.overlaps(placed[j]));
      for (const svg::Box& o : obstacles) CHECK_FALSE(b.overlaps(o));
      // Segments, sampled densely: no sample within the stroke's half width of the box.
      for (const auto& s : segments) {
        for (int t = 0; t <= 500; ++t) {
          const double u = t / 500.0, x = s[0] + u * (s[2] - s[0]), y = s[1] + u * (s[3] - s[1]);
          const bool hit = x > b.x0 - s[4] + 1e-9 && x < b.x1 + s[4] - 1e-9 && y > b.y0 - s[4] + 1e-9 && y < b.y1 + s[4] - 1e-9;
          if (hit) {
            FAIL_CHECK("label " << b.x0 << "," << b.y0 << " meets a segment at " << x << "," << y);
            break;
          }
        }
      }
    }
  }
}

TEST_CASE("polylines clipped to a box stay inside and keep every inside point", "[svg]") {
  SplitMix64 g{3};
  const svg::Box box{100, 50, 300, 200};
  for (int k = 0; k < 200; ++k) {
    std::vector<std::pair<double, double>> pts;
    for (int i = 0; i < 8; ++i) pts.emplace_back(g.uniform(0, 400), g.uniform(0, 250));
    const auto pieces = svg::clip_polyline(pts, box);
    auto near_output = [&](double x, double y) {
      for (const auto& p : pieces) {
        for (std::size_t i = 0; i + 1 < p.size(); ++i) {
          const double dx = p[i + 1].first - p[i].first, dy = p[i + 1].second - p[i].second;
          const double len2 = dx * dx + dy * dy;
          const double u = len2 > 0 ? std::clamp(((x - p[i].first) * dx + (y - p[i].second) * dy) / len2, 0.0, 1.0) : 0.0;
          if (std::hypot(x - p[i].first - u * dx, y - p[i].second - u * dy) < 1e-6) return true;
        }
      }
      return false;
    };
    for (const auto& p : pieces) {
      for (const auto& [x, y] : p) CHECK(box.inflated(1e-9).contains(svg::Box{x, y, x, y}));
    }
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      for (int t = 0; t <= 100; ++t) {
        const double u = t / 100.0;
        const double x = pts[i].first + u * (pts[i + 1].first - pts[i].first);
        const double y = pts[i].second + u * (pts[i + 1].second - pts[i].second);
        if (x > box.x0 + 1e-6 && x < box.x1 - 1e-6 && y > box.y0 + 1e-6 && y < box.y1 - 1e-6) CHECK(near_output(x, y));
      }
    }
  }
}

TEST_CASE("text widths count code points, not bytes", "[svg]") {
  CHECK(svg::text_width("−", 10) == Approx(svg::text_width("+", 10)));
  CHECK(svg::text_width("ab", 12) == Approx(svg::text_width("a", 12) + svg::text_width("b", 12)));
  CHECK(svg::text_width("W", 10) > svg::text_width("i", 10));
  CHECK(count_of(1, "support") == "1 support");
  CHECK(count_of(0, "support") == "0 supports");
  CHECK(count_of(3, "CAFE") == "3 CAFEs");
}

// ---- the space–time diagram -----------------------------------------------------------

TEST_CASE("space-time diagram of every task kind: all labelled, legend complete", "[svg][plan]") {
  const Scenario sc = test::fixture_scenario();
  const Schedule s = build_schedule(sc, test::fixture_plan(sc));
  const SvgDoc doc = check_space_time(sc, s);
  std::set<std::string> labels;
  for (const auto& l : cafes::test::svg_labels(doc)) labels.insert(l.text);
  for (const char* want : {"v1", "v2", "co", "cr ↑", "cr ↓", "mi ↕"}) CHECK(labels.count(want) == 1);
  // one tooltip per dwell entry (crew members each have theirs), one per mirror move and zone
  std::size_t titles = 0;
  for (const auto& e : doc.elements) titles += e.name == "title" ? 1 : 0;
  CHECK(titles == 8 + 1 + 2);
  CHECK(space_time_svg(sc, s) == space_time_svg(sc, s));
}

TEST_CASE("space-time diagrams of the bundled scenarios", "[svg][plan][heavy]") {
  const std::string name = GENERATE(as<std::string>{}, "mixed-mode-lab", "paper-go-and-stop", "greenhouse-40m");
  INFO(name);
  Scenario sc;
  const Schedule s = planned("data/scenarios/" + name + ".json", sc);
  const SvgDoc doc = check_space_time(sc, s);
  if (name == "greenhouse-40m") {
    // 12 CAFEs, 300 tasks: a good share of the tasks still named on the chart
    CHECK(cafes::test::svg_labels(doc).size() >= 300 / 4);
  }
}

TEST_CASE("space-time diagram of 60 CAFEs and 8,400 tasks: checked, and under 1.5 MB", "[svg][plan]") {
  Scenario sc;
  sc.name = "large";
  sc.rig = load_rig_file(cafes::test::source_path("data/rigs/line-200m.json"));
  Schedule s;
  s.scenario = "large";
  s.status = "feasible";
  s.engage_delay_s = sc.rig.clamp.engage_delay_s;
  const double v = sc.rig.drive.speed_mps, delay = s.engage_delay_s;
  SplitMix64 g{5};
  for (int c = 0; c < 60; ++c) {
    CafeSpec cs;
    cs.id = "c" + std::to_string(c + 1);
    cs.position_m = 1.5 + 3.3 * c;
    cs.length_m = 0.3;
    cs.has_zone = true;  // one zone each: too many to list
    cs.zone_min_m = cs.position_m - 1.5, cs.zone_max_m = cs.position_m + 1.5;
    sc.cafes.push_back(cs);
    CafeSchedule cc;
    cc.id = cs.id;
    double t = 0, x = cs.position_m;
    cc.trajectory.push_back({0, x});
    for (int k = 0; k < 140; ++k) {
      const double to = x + (k % 2 ? -0.1 : 0.1), travel = 0.1 / v;
      cc.commands.push_back({t, to > x ? ClampState::upper : ClampState::lower});
      cc.commands.push_back({t + travel, ClampState::stationary});
      cc.trajectory.push_back({t + delay, x});
      cc.trajectory.push_back({t + delay + travel, to});
      const double start = t + delay + travel, end = start + g.uniform(8, 16);
      TaskSpec ts;
      ts.id = "t" + std::to_string(c) + "-" + std::to_string(k);
      ts.position_m = to;
      ts.duration_s = end - start;
      sc.tasks.push_back(ts);
      cc.tasks.push_back({ts.id, "", start, end, to, to, 0.001});
      cc.trajectory.push_back({end, to});
      t = end + 0.3, x = to;
    }
    s.makespan_s = std::max(s.makespan_s, cc.trajectory.back().t_s);
    s.cafes.push_back(std::move(cc));
  }
  std::size_t bytes = 0;
  check_space_time(sc, s, &bytes);
  CHECK(bytes < 1500 * 1000);
}

// ---- sag profile ----------------------------------------------------------------------

TEST_CASE("the drawn sag profile: nodes plus the self-weight bulge of the model", "[svg][sag]") {
  Rig rig = load_rig_file(cafes::test::source_path("data/rigs/greenhouse-40m.json"));
  const double w = rig.cables.count * rig.cables.mass_per_m_kg * kGravity_mps2;
  const double H = rig.cables.count * rig.cables.pretension_N;
  SECTION("unloaded spans between supports: the taut-string parabola") {
    const SagResult r = solve_sag(rig, {});
    const auto prof = sag_profile(rig, r, 32);
    double at_mid = 0;
    for (const auto& [x, z] : prof) {
      if (std::abs(x - 4.0) < 1e-9) at_mid = z;  // middle of the first 8 m span
    }
    CHECK(at_mid == Approx(w * 8.0 * 8.0 / (8 * H)).epsilon(0.01));
    double top = 0;
    for (const auto& [x, z] : prof) top = std::max(top, z);
    CHECK(top == Approx(r.max_sag_m).epsilon(0.005));
  }
  SECTION("CAFEs on the line: the profile's largest sag is the model's") {
    SplitMix64 g{21};
    for (int k = 0; k < 10; ++k) {
      std::vector<PointLoad> loads;
      for (int i = 0; i < 5; ++i) loads.push_back({g.uniform(0.5, 39.5), 1.4});
      const SagResult r = solve_sag(rig, loads);
      double top = 0;
      for (const auto& [x, z] : sag_profile(rig, r, 64)) top = std::max(top, z);
      CHECK(top == Approx(r.max_sag_m).epsilon(0.005));
    }
  }
  SECTION("the paper model has no self-weight: straight segments between its nodes") {
    rig.sag_model = SagModel::paper;
    const SagResult r = solve_sag(rig, {{10.0, 1.4}});
    CHECK(sag_profile(rig, r, 32).size() == r.node_position_m.size());
  }
}

// ---- simulation, design and scale charts (through the command line) --------------------

TEST_CASE("simulation chart: event marks apart, padded y axis, legend for + − 0", "[svg][simulate]") {
  using namespace cafes::test;
  const std::string dir = temp_dir(), sched = dir + "/s.json", svgf = dir + "/z.svg", out = dir + "/sim.json";
  // Three CAFEs share one plot; six get a strip each.
  const bool six = GENERATE(false, true);
  std::string scenario = source_path("data/scenarios/mixed-mode-lab.json");
  std::vector<std::string> ids{"A", "B", "C"};
  if (six) {
    nlohmann::json sc = {{"format", "cafes.scenario/1"}, {"name", "six"}, {"rig", source_path("data/rigs/epfl-1.5m.json")}};
    ids.clear();
    for (int c = 0; c < 6; ++c) {
      ids.push_back("S" + std::to_string(c + 1));
      sc["cafes"].push_back({{"id", ids.back()}, {"position_m", 0.2 + 0.22 * c}, {"length_m", 0.12}});
      sc["tasks"].push_back({{"id", "t" + std::to_string(c)}, {"position_m", 0.25 + 0.22 * c}, {"duration_s", 2},
                             {"cafe", ids.back()}});
    }
    scenario = dir + "/six.json";
    write_file(scenario, sc.dump());
  }
  REQUIRE(run_cafes({"plan", scenario, "-o", sched, "--quiet"}).exit_code == 0);
  const auto r = run_cafes({"simulate", scenario, sched, "-o", out, "--svg", svgf});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const SvgDoc doc = parse_svg(read_file(svgf));
  const auto frames = doc.frames();
  REQUIRE(frames.size() == (six ? 6u : 1u));
  check_labels(doc);
  // One tick per clamp event; the symbols in the lanes, clear of every plot.
  const nlohmann::json j = nlohmann::json::parse(read_file(out));
  std::size_t events = 0;
  for (const auto& c : j["cafes"]) events += c["clamp_events"].size();
  std::size_t ticks = 0;
  for (const auto& e : doc.elements) ticks += e.name == "line" && e.in("event-lanes") && e.num("x1") == e.num("x2") ? 1 : 0;
  CHECK(ticks == events);
  const auto labels = svg_labels(doc);
  CHECK(labels.size() > events / 2);
  for (const auto& l : labels) {
    for (const SvgBox& f : frames) CHECK_FALSE(l.chip.overlaps(f));
    CHECK((l.text == "+" || l.text == "−" || l.text == "0"));
  }
  // Each curve inside the plot drawn after it, with room above and below.
  std::size_t panel = 0;
  std::vector<double> top(frames.size(), 1e9), bottom(frames.size(), -1e9);
  for (const auto& e : doc.elements) {
    if (e.name == "rect" && e.attr.count("class") && e.attr.at("class") == "frame") ++panel;
    if (e.name != "path") continue;
    REQUIRE(panel < frames.size());
    for (const auto& [x, y] : SvgDoc::points(e)) {
      CHECK(frames[panel].contains(x, y));
      top[panel] = std::min(top[panel], y), bottom[panel] = std::max(bottom[panel], y);
    }
  }
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const SvgBox& f = frames[k];
    CHECK(top[k] - f.y0 >= 0.02 * (f.y1 - f.y0));
    CHECK(f.y1 - bottom[k] >= 0.02 * (f.y1 - f.y0));
  }
  const auto texts = doc.texts();
  for (const std::string& id : ids) CHECK(std::find(texts.begin(), texts.end(), id) != texts.end());
  const auto legend = doc.texts_in("legend");
  for (const char* entry : {"clamp on the upper strand (+v)", "clamp on the lower strand (−v)",
                            "clamp on the stationary cable", "+", "−", "0"}) {
    CHECK(std::find(legend.begin(), legend.end(), entry) != legend.end());
  }
}

TEST_CASE("design chart: axes with units, legend, the model's profile, plurals", "[svg][design][heavy]") {
  using namespace cafes::test;
  const std::string house = GENERATE(as<std::string>{}, "tunnel-4x2", "open-field-100m");
  INFO(house);
  const std::string dir = temp_dir(), out = dir + "/d.json", svgf = dir + "/d.svg";
  const auto r = run_cafes({"design", source_path("data/greenhouses/" + house + ".json"), "-o", out, "--svg", svgf, "--quiet"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json d = nlohmann::json::parse(read_file(out));
  const SvgDoc doc = parse_svg(read_file(svgf));
  check_labels(doc);
  const auto frames = doc.frames();
  REQUIRE(frames.size() == 2);  // the plan and the profile
  for (const auto& l : svg_labels(doc)) {
    const bool in_one = std::any_of(frames.begin(), frames.end(), [&](const SvgBox& f) {
      return f.contains(l.chip.x0, l.chip.y0) && f.contains(l.chip.x1, l.chip.y1);
    });
    CHECK(in_one);
  }
  const auto texts = doc.texts();
  for (const char* label : {"x along the lines (m)", "y (m)", "x along the line (m)", "cable height (mm"}) CHECK(contains(texts, label));
  // Numbers under both x axes, increasing to the right.
  for (const SvgBox& f : frames) {
    std::vector<std::pair<double, double>> ticks;  // (x, value)
    for (const auto& e : doc.elements) {
      if (e.name != "text" || std::abs(e.num("y") - (f.y1 + 16)) > 0.2) continue;
      ticks.emplace_back(e.num("x"), std::stod(e.text));
    }
    REQUIRE(ticks.size() >= 3);
    std::sort(ticks.begin(), ticks.end());
    for (std::size_t i = 1; i < ticks.size(); ++i) CHECK(ticks[i].second > ticks[i - 1].second);
  }
  const auto legend = doc.texts_in("legend");
  for (const char* entry : {"crop bed out of reach", "crop bed within the arms' reach", "reach of a line", "CAFE line",
                            "end anchor", "cable (nodes + own weight between)", "anchor / support", "CAFE", "sag limit"}) {
    CHECK(contains(legend, entry));
  }
  bool supports = false;
  for (const auto& l : d["lines"]) supports = supports || !l["supports_m"].empty();
  CHECK(contains(legend, "intermediate support") == supports);
  // No "1 supports", "1 lines", "1 CAFEs".
  static const std::regex wrong_plural("(^|[^0-9.])1 (supports|lines|CAFEs|cables)\\b");
  for (const auto& t : texts) CHECK_FALSE(std::regex_search(t, wrong_plural));
  if (house == "open-field-100m") {
    // Between the two supports (35 m and 70 m) there is no CAFE: the cable is drawn
    // curved by its own weight, w·l²/(8H) at mid-span, not as a straight chord.
    const auto& line = d["lines"][0];
    REQUIRE(line["supports_m"].size() == 2);
    const SvgBox f = frames[1];
    // data → pixel map of the profile from its x ticks (m) and y ticks (mm)
    std::vector<std::pair<double, double>> xt, yt;
    for (const auto& e : doc.elements) {
      if (e.name != "text") continue;
      if (std::abs(e.num("y") - (f.y1 + 16)) < 0.2) xt.emplace_back(std::stod(e.text), e.num("x"));
      if (std::abs(e.num("x") - (f.x0 - 6)) < 0.2 && e.num("y") > f.y0 && e.num("y") < f.y1 + 5) {
        yt.emplace_back(std::stod(e.text), e.num("y") - 4);
      }
    }
    REQUIRE(xt.size() >= 2);
    REQUIRE(yt.size() >= 2);
    auto px_of = [&](double xm) { return xt[0].second + (xm - xt[0].first) * (xt[1].second - xt[0].second) / (xt[1].first - xt[0].first); };
    auto mm_of = [&](double py) { return yt[0].first + (py - yt[0].second) * (yt[1].first - yt[0].first) / (yt[1].second - yt[0].second); };
    const double a = line["supports_m"][0], b = line["supports_m"][1];
    double deepest = 0;
    for (const auto& e : doc.elements) {
      if (e.name != "path" || e.attr.at("stroke") != "#d55e00") continue;
      for (const auto& [x, y] : SvgDoc::points(e)) {
        if (x > px_of(a) + 1 && x < px_of(b) - 1) deepest = std::min(deepest, mm_of(y));
      }
    }
    const nlohmann::json house_json = nlohmann::json::parse(read_file(source_path("data/greenhouses/open-field-100m.json")));
    const double w = house_json["cable"]["count"].get<double>() * house_json["cable"]["mass_per_m_kg"].get<double>() * 9.81;
    const double H = house_json["cable"]["count"].get<double>() * line["pretension_per_cable_N"].get<double>();
    CHECK(-deepest == Approx(1000 * w * (b - a) * (b - a) / (8 * H)).epsilon(0.03));
  }
}

TEST_CASE("scale chart: curves inside their panels, legends, singular and plural", "[svg][scale]") {
  using namespace cafes::test;
  const std::string dir = temp_dir(), svgf = dir + "/scale.svg";
  const auto r = run_cafes({"scale", source_path("data/rigs/epfl-1.5m.json"), "-o", dir + "/s.json", "--svg", svgf});
  REQUIRE(r.exit_code == 0);
  const SvgDoc doc = parse_svg(read_file(svgf));
  check_labels(doc);
  const auto frames = doc.frames();
  REQUIRE(frames.size() == 5);
  // Every path lies inside the frame it belongs to (the frame drawn after it).
  std::size_t panel = 0;
  for (const auto& e : doc.elements) {
    if (e.name == "rect" && e.attr.count("class") && e.attr.at("class") == "frame") ++panel;
    if (e.name != "path") continue;
    REQUIRE(panel < frames.size());
    for (const auto& [x, y] : SvgDoc::points(e)) CHECK(frames[panel].contains(x, y));
  }
  const auto texts = doc.texts();
  CHECK(contains(texts, "1 CAFE per span"));
  CHECK(contains(texts, "2 CAFEs per span"));
  CHECK(contains(texts, "6 cables"));
  const auto legend = doc.texts_in("legend");
  for (const char* entry : {"span 2 m", "span 50 m", "limit 13 mm", "1 CAFE", "8 CAFEs", "breaking load 7000 N"}) {
    CHECK(contains(legend, entry));
  }
}
