#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <limits>
#include <set>

#include "cafes/core/json_view.hpp"
#include "cafes/core/splitmix64.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/large_scenario.hpp"
#include "tests/support/schedule_fixture.hpp"

using namespace cafes;

namespace {

std::string rules(const std::vector<Violation>& vs) {
  std::string out;
  for (const Violation& v : vs) out += v.rule + " [" + v.cafe + "/" + v.task + " @" + std::to_string(v.t_s) + "]: " + v.message + "\n";
  return out;
}

bool has(const std::vector<Violation>& vs, const std::string& rule) {
  for (const Violation& v : vs) {
    if (v.rule == rule) return true;
  }
  return false;
}

/// One way of breaking the valid fixture: on the scenario, the plan (then rebuilt) or the
/// schedule document, and the rule the verifier must name.
struct Break {
  std::string name;
  std::string rule;
  std::function<void(Scenario&, PlanResult&)> on_plan;
  std::function<void(Scenario&, Schedule&)> on_schedule;
};

ScheduledTask& entry(Schedule& s, int cafe, const std::string& task, const std::string& phase = "") {
  for (ScheduledTask& e : s.cafes[cafe].tasks) {
    if (e.task == task && e.phase == phase) return e;
  }
  throw std::runtime_error("no entry " + task);
}

}  // namespace

TEST_CASE("the hand-timed fixture plan passes every rule", "[verify]") {
  const Scenario sc = test::fixture_scenario();
  const Schedule s = build_schedule(sc, test::fixture_plan(sc));
  const auto vs = verify_schedule(sc, s);
  INFO(rules(vs));
  CHECK(vs.empty());
}

TEST_CASE("a dwell one step of the 1 us grid short is within the tolerance, two are not", "[verify]") {
  // Entries are written on the µs grid, so a dwell that rounding shortens is exactly 1 µs short;
  // the difference of its grid values then falls on either side of that by float noise alone
  // (0.1995 to 12.199499 is 11.999998999999999 s). Many starts, so both sides occur.
  const Scenario sc = test::fixture_scenario();
  Schedule base = build_schedule(sc, test::fixture_plan(sc));
  const double d = entry(base, 0, "v1").end_s - entry(base, 0, "v1").start_s;
  int noisy = 0;
  for (int k = 1; k <= 200; ++k) {
    const double start = std::nearbyint(k * 0.0997 * 1e6) / 1e6;
    for (int steps : {1, 2}) {
      Schedule s = base;
      ScheduledTask& e = entry(s, 0, "v1");
      e.start_s = start;
      e.end_s = std::nearbyint((start + d - steps * 1e-6) * 1e6) / 1e6;
      if (steps == 1 && e.end_s - e.start_s < d - 1e-6) ++noisy;
      INFO("start " << start << ", " << steps << " µs short");
      CHECK(has(verify_schedule(sc, s), "duration") == (steps == 2));
    }
  }
  CHECK(noisy > 0);
}

TEST_CASE("hand-broken schedules fail verify with the right rule", "[verify]") {
  const double T = 40;  // after the fixture's makespan (~24 s)
  const std::vector<Break> breaks = {
      {"two commands too close", "switch-time",
       [&](Scenario&, PlanResult& p) {
         p.commands[0].push_back({T, ClampState::upper});
         p.commands[0].push_back({T + 0.1, ClampState::stationary});
       },
       nullptr},
      {"skipped cam order", "cam-order",
       [&](Scenario&, PlanResult& p) {
         p.commands[0].push_back({T, ClampState::upper});
         p.commands[0].push_back({T + 1, ClampState::lower});
         p.commands[0].push_back({T + 2, ClampState::stationary});
       },
       nullptr},
      {"a repeated clamp", "cam-order",
       [&](Scenario&, PlanResult& p) { p.commands[1].push_back({T, ClampState::stationary}); }, nullptr},
      {"crossing", "non-crossing",
       [&](Scenario& sc, PlanResult& p) {
         sc.cafes[1].zone_min_m = sc.rig.travel_min_m;  // only the crossing is wrong
         p.commands[1].push_back({T, ClampState::lower});
         p.commands[1].push_back({T + 0.6 / 0.105, ClampState::stationary});  // 0.8 m → 0.2 m, onto A
       },
       nullptr},
      {"bodies too close without crossing", "non-crossing",
       [&](Scenario& sc, PlanResult& p) {
         sc.cafes[1].zone_min_m = sc.rig.travel_min_m;
         p.commands[1].push_back({T, ClampState::lower});
         p.commands[1].push_back({T + 0.5 / 0.105, ClampState::stationary});  // 0.1 m apart, 0.14 needed
       },
       nullptr},
      {"zone exit", "zone",
       [&](Scenario&, PlanResult& p) {
         p.commands[1].push_back({T, ClampState::lower});
         p.commands[1].push_back({T + 0.35 / 0.105, ClampState::stationary});  // to 0.45 m, zone starts at 0.5
       },
       nullptr},
      {"travel range exit", "travel",
       [&](Scenario&, PlanResult& p) {
         p.commands[1].push_back({T, ClampState::upper});
         p.commands[1].push_back({T + 0.65 / 0.105, ClampState::stationary});  // to 1.45 m
       },
       nullptr},
      {"never stops", "ends-moving", [&](Scenario&, PlanResult& p) { p.commands[0].push_back({T, ClampState::lower}); },
       nullptr},
      {"command before ready", "ready", [&](Scenario& sc, PlanResult&) { sc.cafes[0].ready_s = 1.0; }, nullptr},
      {"capacity exceeded", "capacity", [&](Scenario& sc, PlanResult&) { sc.rig.drive.max_clamped = 1; }, nullptr},
      {"clamp-ons not staggered", "stagger", [&](Scenario& sc, PlanResult&) { sc.options.stagger_s = 1.0; },
       nullptr},
      {"task too short", "duration", nullptr, [](Scenario&, Schedule& s) { entry(s, 0, "v1").end_s -= 1.0; }},
      {"carry place too short", "duration", nullptr,
       [](Scenario&, Schedule& s) {
         entry(s, 0, "cr", "place").end_s -= 0.5;
         entry(s, 1, "cr", "place").end_s -= 0.5;
       }},
      {"wrong position", "position", nullptr,
       [](Scenario& sc, Schedule&) { sc.tasks[sc.task_index("v1")].position_m = 0.52; }},
      {"entry claims a wrong position", "position", nullptr,
       [](Scenario&, Schedule& s) { entry(s, 1, "co").position_m += 0.01; }},
      {"moving during the dwell", "stationary", nullptr,
       [](Scenario&, Schedule& s) { entry(s, 0, "v1").end_s += 1.0; }},
      {"due missed", "due", nullptr, [](Scenario& sc, Schedule&) { sc.tasks[sc.task_index("v2")].due_s = 5.0; }},
      {"released too early", "release", nullptr,
       [](Scenario& sc, Schedule&) { sc.tasks[sc.task_index("v1")].release_s = 3.0; }},
      {"precedence broken", "precedence", nullptr,
       [](Scenario& sc, Schedule&) { sc.tasks[sc.task_index("v1")].after = {sc.task_index("cr")}; }},
      {"carry members desynchronised", "carry-sync",
       [](Scenario&, PlanResult& p) {
         // B stops the carry move 0.2 s late
         for (ClampCommand& c : p.commands[1]) {
           if (c.clamp == ClampState::stationary && c.t_s > p.tasks[3].pick_end_s && c.t_s < p.tasks[3].place_start_s) {
             c.t_s += 0.2;
           }
         }
       },
       nullptr},
      {"mirror not symmetric", "mirror",
       [](Scenario&, PlanResult& p) {
         // B's mirror move starts (and stops) 0.3 s late
         p.commands[1][p.commands[1].size() - 2].t_s += 0.3;
         p.commands[1].back().t_s += 0.3;
       },
       nullptr},
      {"crew member missing", "crew", nullptr,
       [](Scenario&, Schedule& s) {
         auto& t = s.cafes[1].tasks;
         t.erase(t.begin() + 1);  // B's "co"
       }},
      {"wrong named crew", "crew", nullptr,
       [](Scenario& sc, Schedule&) {
         sc.tasks[sc.task_index("v2")].cafes = {0};  // v2 must be A's, B did it
       }},
      {"crew not working together", "crew-sync", nullptr,
       [](Scenario&, Schedule& s) {
         entry(s, 1, "co").start_s += 0.5;
       }},
      {"task missing", "task-missing", nullptr,
       [](Scenario&, Schedule& s) {
         auto& t = s.cafes[1].tasks;
         t.erase(t.begin());  // B's v2
       }},
      {"unknown task", "task-unknown", nullptr,
       [](Scenario&, Schedule& s) { s.cafes[0].tasks.push_back({"zz", "", 30, 31, 0.2, 0.2, 0.0}); }},
      {"task done twice", "task-once", nullptr,
       [](Scenario&, Schedule& s) { s.cafes[0].tasks.push_back(s.cafes[0].tasks[0]); }},
      {"two tasks at once", "one-at-a-time", nullptr,
       [](Scenario&, Schedule& s) {
         ScheduledTask& co = entry(s, 0, "co");
         entry(s, 0, "v1").end_s = co.start_s + 1.0;
       }},
      {"makespan wrong", "makespan", nullptr, [](Scenario&, Schedule& s) { s.makespan_s += 1.0; }},
      {"bound above the makespan", "lower-bound", nullptr,
       [](Scenario&, Schedule& s) { s.lower_bound_s = s.makespan_s + 1.0; }},
      {"optimal without proof", "status", nullptr, [](Scenario&, Schedule& s) { s.status = "optimal"; }},
      {"trajectory inconsistent with commands", "trajectory", nullptr,
       [](Scenario&, Schedule& s) { s.cafes[0].trajectory[2].position_m += 0.01; }},
      {"sag wrong", "sag", nullptr, [](Scenario&, Schedule& s) { entry(s, 0, "v1").sag_m *= 2; }},
      {"CAFE missing", "cafes", nullptr, [](Scenario&, Schedule& s) { s.cafes.pop_back(); }},
      {"schedule for another drive speed", "rig", nullptr, [](Scenario&, Schedule& s) { s.speed_mps = 0.1; }},
      {"commands out of order", "command-order", nullptr,
       [](Scenario&, Schedule& s) { std::swap(s.cafes[0].commands[0], s.cafes[0].commands[1]); }},
  };
  for (const Break& b : breaks) {
    INFO(b.name);
    Scenario sc = test::fixture_scenario();
    PlanResult p = test::fixture_plan(sc);
    if (b.on_plan) b.on_plan(sc, p);
    Schedule s = build_schedule(sc, p);
    if (b.on_schedule) b.on_schedule(sc, s);
    const auto vs = verify_schedule(sc, s);
    INFO(rules(vs));
    CHECK(has(vs, b.rule));
    for (const Violation& v : vs) CHECK(!v.message.empty());
  }
}

TEST_CASE("non-crossing is checked between knots, not only at them", "[verify]") {
  // A moves right while B moves left: their knots are far apart in time, the closest
  // approach falls between knots of each trajectory
  Scenario sc = test::fixture_scenario();
  sc.tasks.clear();
  sc.cafes[0].zone_max_m = sc.cafes[1].zone_max_m = sc.rig.travel_max_m;
  sc.cafes[0].zone_min_m = sc.cafes[1].zone_min_m = sc.rig.travel_min_m;
  PlanResult p;
  p.status = PlanStatus::feasible;
  const double v = sc.rig.drive.speed_mps;
  // A: 0.3 → 0.5 from t = 0; B: 0.8 → 0.55 from t = 5. At A's knots B is still far away;
  // the violation shows only at B's own knot.
  p.commands = {{{0, ClampState::upper}, {0.2 / v, ClampState::stationary}},
                {{5, ClampState::lower}, {5 + 0.25 / v, ClampState::stationary}}};
  Schedule s = build_schedule(sc, p);
  s.makespan_s = 0;
  auto vs = verify_schedule(sc, s);
  INFO(rules(vs));
  REQUIRE(has(vs, "non-crossing"));
  // and a close shave that stays clear passes: B stops 0.15 m from A (0.14 m needed)
  p.commands = {{{0, ClampState::upper}, {0.2 / v, ClampState::stationary}},
                {{5, ClampState::lower}, {5 + 0.15 / v, ClampState::stationary}}};
  s = build_schedule(sc, p);
  vs = verify_schedule(sc, s);
  INFO(rules(vs));
  CHECK(vs.empty());
}

TEST_CASE("non-crossing: the first and closest approach the verifier reports are the brute-force ones",
          "[verify]") {
  // Seeded random back-and-forth moves of both fixture CAFEs; the straightforward check
  // interpolates the schedule's own knots at every knot of either CAFE.
  Scenario sc = test::fixture_scenario();
  sc.tasks.clear();
  for (CafeSpec& c : sc.cafes) c.has_zone = false;
  const double need = 0.5 * (sc.cafes[0].length_m + sc.cafes[1].length_m) + sc.rig.min_gap_m;
  const double v = sc.rig.drive.speed_mps, sw = sc.rig.clamp.switch_time_s;
  SplitMix64 g{GENERATE(1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u)};
  int checked = 0, crossing = 0;
  for (int round = 0; round < 40; ++round) {
    PlanResult p;
    p.status = PlanStatus::feasible;
    p.commands.resize(2);
    for (int c = 0; c < 2; ++c) {
      double t = g.uniform(0, 2);
      for (int m = 0; m < 6; ++m) {
        const double d = g.uniform(0.3, 2.5);
        p.commands[c].push_back({t, g.below(2) ? ClampState::upper : ClampState::lower});
        p.commands[c].push_back({t + d, ClampState::stationary});
        t += d + sw + g.uniform(0, 2);
      }
    }
    const Schedule s = build_schedule(sc, p);
    const auto& ka = s.cafes[0].trajectory;
    const auto& kb = s.cafes[1].trajectory;
    auto at = [](const std::vector<Knot>& k, double t) {
      if (t <= k.front().t_s) return k.front().position_m;
      for (std::size_t i = 1; i < k.size(); ++i) {
        if (t <= k[i].t_s) {
          const double dt = k[i].t_s - k[i - 1].t_s;
          return dt <= 0 ? k[i].position_m
                         : k[i - 1].position_m + (k[i].position_m - k[i - 1].position_m) * (t - k[i - 1].t_s) / dt;
        }
      }
      return k.back().position_m;
    };
    std::vector<double> times;
    for (const Knot& k : ka) times.push_back(k.t_s);
    for (const Knot& k : kb) times.push_back(k.t_s);
    std::sort(times.begin(), times.end());
    double first = -1, worst = std::numeric_limits<double>::infinity();
    bool near_threshold = false;
    for (double t : times) {
      const double d = at(kb, t) - at(ka, t);
      near_threshold = near_threshold || std::abs(d - need) < 1e-4;
      if (d < need) {
        if (first < 0) first = t;
        worst = std::min(worst, d);
      }
    }
    if (near_threshold) continue;  // knots are rounded to the µm: too close to call
    ++checked;
    const auto vs = verify_schedule(sc, s);
    INFO(rules(vs));
    const auto it = std::find_if(vs.begin(), vs.end(), [](const Violation& x) { return x.rule == "non-crossing"; });
    REQUIRE((it != vs.end()) == (first >= 0));
    if (first < 0) continue;
    ++crossing;
    CHECK(it->t_s == Approx(first).margin(1e-5));
    double within = std::numeric_limits<double>::quiet_NaN();  // "... come within X m (centres, ..."
    const auto w = it->message.find("within ");
    REQUIRE(w != std::string::npos);
    std::sscanf(it->message.c_str() + w, "within %lf", &within);
    CHECK(within == Approx(worst).margin(2e-6));  // the knots are on the µm grid
  }
  CHECK(checked > 20);
  CHECK(crossing > 0);
  CHECK(crossing < checked);
}

TEST_CASE("sag: the verifier flags exactly the entries whose sag_m is off, over many entries", "[verify]") {
  // more entries than one block of the verifier's (threaded) sag check
  const Scenario sc = scenario_from_json(JsonView(test::large_scenario_json(4, 300), "large"));
  PlanOptions opt;
  opt.effort = 0.02;
  opt.time_limit_s = 30;
  const PlanResult r = plan(sc, opt);
  REQUIRE((r.status == PlanStatus::feasible || r.status == PlanStatus::optimal));
  Schedule s = build_schedule(sc, r);
  REQUIRE(verify_schedule(sc, s).empty());
  SplitMix64 g{GENERATE(11u, 12u, 13u)};
  std::set<std::pair<std::string, std::string>> off;  // (CAFE, task)
  std::size_t entries = 0;
  for (CafeSchedule& cs : s.cafes) {
    for (ScheduledTask& e : cs.tasks) {
      ++entries;
      if (g.below(20) == 0) {
        e.sag_m += (g.below(2) ? 1 : -1) * (2e-6 + 1e-2 * std::abs(e.sag_m));
        off.emplace(cs.id, e.task);
      }
    }
  }
  REQUIRE(entries > 300);
  REQUIRE(!off.empty());
  std::set<std::pair<std::string, std::string>> flagged;
  for (const Violation& v : verify_schedule(sc, s)) {
    CHECK(v.rule == "sag");
    flagged.emplace(v.cafe, v.task);
  }
  CHECK(flagged == off);
}
