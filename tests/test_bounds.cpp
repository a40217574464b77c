// The lower bounds (planner/motion/engine/bounds.*), each function on its own, against
// optima computed elsewhere: the exact brute-force search of tests/support/brute_force.cpp
// on tiny random scenarios, the exact mode (itself checked against the brute force) on larger
// QCSP-like ones, and the published QCSP optima. A bound above an optimum fails.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "cafes/core/splitmix64.hpp"
#include "cafes/planner/motion/engine/bounds.hpp"
#include "cafes/planner/motion/engine/exact.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/bound_parts.hpp"
#include "tests/support/brute_force.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/qcsp_instance.hpp"
#include "tests/support/random_instances.hpp"
#include "tests/support/tiny_scenario.hpp"

using namespace cafes;

namespace {

/// A level line of `length_m` whose CAFEs may travel all of it, `min_gap_m` apart, at
/// `speed_mps`, switching in `switch_s`, with no engage delay and an unlimited drive.
void line_rig(Scenario& s, double length_m, double min_gap_m, double speed_mps, double switch_s) {
  s.rig.travel_min_m = 0;
  s.rig.travel_max_m = length_m;
  s.rig.span_m = length_m;
  s.rig.min_gap_m = min_gap_m;
  s.rig.drive.speed_mps = speed_mps;
  s.rig.drive.max_clamped.reset();
  s.rig.clamp.switch_time_s = switch_s;
  s.rig.clamp.engage_delay_s = 0;
}

/// The plan of `s` under a work limit of `effort` (the same on every machine).
PlanResult plan_with_effort(const Scenario& s, double effort) {
  PlanOptions po;
  po.time_limit_s = 600;  // a safety stop only
  po.effort = effort;
  return plan(s, po);
}

/// CAFEs "c<x>" standing at `positions_m`, left to right.
void cafes_at(Scenario& s, std::initializer_list<double> positions_m) {
  for (double x : positions_m) {
    CafeSpec c;
    c.id = "c" + std::to_string(static_cast<int>(x));
    c.position_m = x;
    s.cafes.push_back(c);
  }
}

/// `count` visits of `duration_s` at `x_m` (ids "t<x>-<i>").
void visits(Scenario& s, double x_m, int count, double duration_s) {
  for (int i = 0; i < count; ++i) {
    TaskSpec t;
    t.id = "t" + std::to_string(static_cast<int>(x_m)) + "-" + std::to_string(i);
    t.position_m = x_m;
    t.duration_s = duration_s;
    s.tasks.push_back(t);
  }
}

/// A visit by two CAFEs `separation_m` apart about `crew_x_m`, for `crew_s` (id "crew").
void crew_visit(Scenario& s, double crew_x_m, double separation_m, double crew_s) {
  TaskSpec crew;
  crew.id = "crew";
  crew.crew = 2;
  crew.separation_m = separation_m;
  crew.position_m = crew_x_m;
  crew.duration_s = crew_s;
  s.tasks.push_back(crew);
}

/// Two or three CAFEs and single-CAFE visits only, dwells close together (what the
/// interference and assignment bounds are about); integral data, speed 1.
Scenario solo_scenario(std::uint64_t seed) {
  SplitMix64 g{seed * 104729 + 3};
  Scenario s;
  s.name = "solo-" + std::to_string(seed);
  const int n = g.in(1, 3) == 3 ? 3 : 2;
  const int L = g.in(5, 7);
  const int min_gap = g.in(1, 3);
  const bool one_on_the_drive = g.chance(0.2);
  line_rig(s, L, min_gap, 1, g.chance(0.3) ? 1 : 0);
  if (one_on_the_drive) s.rig.drive.max_clamped = 1;
  const int gap = static_cast<int>(s.rig.min_gap_m);
  if ((n - 1) * gap > L) return s;  // no room: compiled as infeasible, skipped
  int lo = 0;
  for (int c = 0; c < n; ++c) {
    const int room = L - (n - 1 - c) * gap;
    CafeSpec cs;
    cs.id = "c" + std::to_string(c);
    cs.position_m = g.in(lo, std::max(lo, std::min(room, lo + 2)));
    cs.ready_s = g.chance(0.2) ? 1 : 0;
    s.cafes.push_back(cs);
    lo = static_cast<int>(cs.position_m) + gap;
  }
  const int m = g.in(2, n == 2 ? 6 : 5);
  const int centre = g.in(0, L);
  for (int j = 0; j < m; ++j) {
    TaskSpec t;
    t.id = "t" + std::to_string(j);
    t.position_m = std::max(0, std::min(L, centre + g.in(-2, 2)));
    t.duration_s = g.in(1, 3);
    if (g.chance(0.15)) t.release_s = g.in(1, 2);
    if (j > 0 && g.chance(0.15)) t.after = {g.in(0, j - 1)};
    s.tasks.push_back(t);
  }
  return s;
}

/// Checks every bound of `sc` against its brute-force optimum; returns false when skipped.
bool check_against_optimum(const Scenario& sc, int& tight) {
  const engine::CompileResult cr = engine::compile(sc, 0);
  if (cr.infeasible) return false;
  const double opt = brute::optimum_makespan(sc, 60);
  if (opt < 0) return false;
  const test::NamedBounds parts = test::bound_parts(cr.problem);
  for (const auto& [name, value] : parts) {
    INFO(sc.name << ": " << name << " bound " << value << ", optimum " << opt);
    CHECK(value <= opt + 1e-9);
  }
  // cut short after any number of polls of the stop condition: weaker, never invalid
  const engine::Bounds base = engine::lower_bounds(cr.problem);
  for (int polls : {0, 1, 2, 4, 8, 16}) {
    int left = polls;
    const double cut = engine::strong_bounds(cr.problem, base, [&] { return left-- <= 0; }).lower_bound_s;
    INFO(sc.name << ": strong bound cut short after " << polls << " polls " << cut << ", optimum " << opt);
    CHECK(cut <= opt + 1e-9);
    CHECK(cut <= parts.back().second + 1e-9);
    CHECK(cut >= base.lower_bound_s - 1e-9);
  }
  if (parts.back().second >= opt - 1e-9) ++tight;
  return true;
}

/// Two to four cranes in the QCSP form (travel 1, safety 1 or 2), random starts and ready times, a
/// dense group of bays closer than the gap (four heavy tasks) among light ones, each bay a chain,
/// a few precedences across bays.
qcsp::Instance dense_window_instance(std::uint64_t seed) {
  SplitMix64 g{seed * 7919 + 5};
  qcsp::Instance I;
  I.cranes = g.in(2, 4);
  I.safety = g.in(1, 2);
  I.bays = g.in(2 * I.cranes + 1, 2 * I.cranes + 4) + (I.safety - 1) * I.cranes;
  for (int c = 0, at = 1; c < I.cranes; ++c) {
    at += c == 0 ? g.in(0, 1) : I.safety + 1 + g.in(0, 1);
    at = std::min(at, I.bays - (I.cranes - 1 - c) * (I.safety + 1));
    I.start.push_back(at);
    I.ready.push_back(g.chance(0.3) ? g.in(1, 4) : 0);
  }
  const int dense = g.in(1, I.bays - 1);
  I.n = g.in(7, 11);
  for (int j = 0; j < I.n; ++j) {
    const bool heavy = j < 4;
    I.bay.push_back(heavy ? std::min(I.bays, dense + j % (I.safety + 1)) : g.in(1, I.bays));
    I.p.push_back(heavy ? g.in(4, 9) : g.in(1, 5));
  }
  for (int a = 0; a < I.n; ++a)
    for (int b = a + 1; b < I.n; ++b)
      if (I.bay[a] == I.bay[b] || g.chance(0.03)) I.phi.push_back({a, b});
  return I;
}

}  // namespace

TEST_CASE("no lower bound exceeds the brute-force optimum of a tiny random scenario", "[bounds][brute]") {
  // seeds other than the ones test_engine_brute.cpp plans (and whose brute force is quick)
  int compared = 0, tight = 0;
  const int seeds = test::random_instances(19);
  for (std::uint64_t seed = 111; seed < 111 + static_cast<std::uint64_t>(seeds); ++seed)
    if (check_against_optimum(test::tiny_scenario(seed), tight)) ++compared;
  INFO(compared << " compared, the bound reaches the optimum on " << tight);
  CHECK(2 * compared >= seeds);
  CHECK(tight > 0);
}

TEST_CASE("no lower bound exceeds the brute-force optimum of close single-CAFE dwells", "[bounds][brute][heavy]") {
  int compared = 0, tight = 0;
  const int seeds = test::random_instances(20);
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(seeds); ++seed)
    if (check_against_optimum(solo_scenario(seed), tight)) ++compared;
  INFO(compared << " compared, the bound reaches the optimum on " << tight);
  CHECK(2 * compared >= seeds);
  CHECK(tight > 0);
}

TEST_CASE("the planner reports the strong bound as it is (or what the exact mode proves), never clamped to its makespan", "[bounds]") {
  const int seeds = test::random_instances(20);
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(seeds); ++seed) {
    const Scenario sc = solo_scenario(seed);
    const engine::CompileResult cr = engine::compile(sc, 0);
    if (cr.infeasible) continue;
    const PlanResult r = plan_with_effort(sc, 0.01);
    if (r.status != PlanStatus::optimal && r.status != PlanStatus::feasible) continue;
    const double lb = engine::strong_bounds(cr.problem, engine::lower_bounds(cr.problem)).lower_bound_s;
    INFO(sc.name);
    if (engine::exact_applies(cr.problem)) {
      // the exact mode proves the optimum of these (test_exact.cpp): its bound, not less
      CHECK(r.lower_bound_s >= lb - 1e-12);
      CHECK(r.status == PlanStatus::optimal);
      CHECK(r.lower_bound_s == Approx(r.makespan_s).margin(1e-9));
      continue;
    }
    CHECK(r.lower_bound_s == Approx(lb).margin(1e-12));
    CHECK((r.status == PlanStatus::optimal) == (r.makespan_s <= lb * (1 + 1e-9)));
  }
}

TEST_CASE("two dwells closer than the gap: the lag between them is min(d, g - d) / v", "[bounds]") {
  // two CAFEs at 0 and 10 on a 10 m line (gap 3), tasks of 5 s at 4 and 5 m: whoever does
  // them, they cannot overlap and 1 m (the same CAFE moving) separates them
  Scenario s;
  s.name = "close";
  line_rig(s, 10, 3, 0.5, 0);
  for (double x : {4.0, 6.0}) {
    CafeSpec c;
    c.id = "c" + std::to_string(static_cast<int>(x));
    c.position_m = x;
    s.cafes.push_back(c);
  }
  s.cafes[1].position_m = 9;
  for (double x : {4.0, 5.0}) {
    TaskSpec t;
    t.id = "t" + std::to_string(static_cast<int>(x));
    t.position_m = x;
    t.duration_s = 5;
    s.tasks.push_back(t);
  }
  const engine::CompileResult cr = engine::compile(s, 0);
  REQUIRE_FALSE(cr.infeasible);
  // CAFE c4 starts on task t4: 5 s there, 1 m at 0.5 m/s, 5 s at 5 m
  CHECK(engine::interference_bound(cr.problem, engine::lower_bounds(cr.problem)) == Approx(12.0));
  // with a gap of 1.5 m the other CAFE standing 1.5 m from t4 only needs 0.5 m: 1 s
  s.rig.min_gap_m = 1.5;
  const engine::CompileResult cr2 = engine::compile(s, 0);
  REQUIRE_FALSE(cr2.infeasible);
  CHECK(engine::interference_bound(cr2.problem, engine::lower_bounds(cr2.problem)) == Approx(11.0));
}

TEST_CASE("window split: never above the exact optimum of a dense bay group, and reaching it where the others fall short", "[bounds]") {
  // the optima from the exact mode, itself checked against the brute force (test_exact.cpp)
  int compared = 0, closed = 0;
  const int seeds = test::random_instances(400);
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(seeds); ++seed) {
    const Scenario sc = qcsp::to_scenario(dense_window_instance(seed), "dense-" + std::to_string(seed));
    const engine::CompileResult cr = engine::compile(sc, 0);
    if (cr.infeasible) continue;
    const engine::Bounds base = engine::lower_bounds(cr.problem);
    const engine::ExactResult r = engine::exact_search(cr.problem, base, std::numeric_limits<double>::infinity(),
                                                       base.lower_bound_s, [](long long) { return false; });
    REQUIRE(r.complete);
    if (!r.found) continue;
    const double split = engine::window_split_bound(cr.problem, base);
    INFO(sc.name << ": window split " << split << ", optimum " << r.makespan_s);
    CHECK(split <= r.makespan_s + 1e-9);
    double others = 0;
    for (const auto& [name, value] : test::bound_parts(cr.problem))
      if (name != "window split" && name != "strong") others = std::max(others, value);
    if (split >= r.makespan_s - 1e-9 && others < r.makespan_s - 1e-9) ++closed;
    ++compared;
  }
  INFO(compared << " compared, the window split alone reaches the optimum on " << closed);
  CHECK(compared == seeds);
  CHECK(20 * closed >= seeds);  // 62 of the 400, 7 of the first 100 (the sanitizer build runs those)
}

TEST_CASE("window split on QCSP: the dense bay pair decides three published optima the one-machine window misses", "[bounds][qcsp]") {
  // C/n075_q6_03: bays 5 and 6 (585 and 595 of work) one crane at a time, 1181 with the setup;
  // served from t = 0 only from bay 5 by the crane starting there, the cranes above it cannot do
  // the 3,647 above bay 6 in time: 1182. B/n055_q4_09: bays 3 and 4, 800 -> 801. C/n080_q6_06:
  // bays 17 and 18 (1,108), 1115; only the sixth crane reaches bays 19-20 (577), so the fifth
  // serves the pair, 8 bays from its start (the sixth moving ahead of it), + 1 setup: 1117.
  const std::tuple<std::string, double, double> cases[] = {
      {"C/n075_q6_03.txt", 1182, 1181}, {"B/n055_q4_09.txt", 801, 800}, {"C/n080_q6_06.txt", 1117, 1115}};
  for (const auto& [file, opt, window] : cases) {
    const Scenario sc = qcsp::to_scenario(qcsp::read_instance(test::source_path("data/benchmarks/qcsp/" + file)), file);
    const engine::CompileResult cr = engine::compile(sc, 0);
    REQUIRE_FALSE(cr.infeasible);
    const engine::Bounds base = engine::lower_bounds(cr.problem);
    INFO(file);
    CHECK(engine::interference_bound(cr.problem, base) == Approx(window));
    CHECK(engine::window_split_bound(cr.problem, base) == Approx(opt));
    CHECK(engine::strong_bounds(cr.problem, base).lower_bound_s == Approx(opt));
  }
}

TEST_CASE("the travel term: every place a CAFE must stand needs a leg of the switch time, unless a carry brings it there", "[bounds]") {
  // CAFEs A at 0 and B at 2 (speed 1, switch time 1): a carry picks with A at 0 and B at 2 (their
  // starts), 1 s, moves 2 m (2 s), places with B at 4, 1 s; then B visits 4 for 1 s without a
  // leg: the optimum is 5 s, and B alone must do 5 s of it
  Scenario s;
  s.name = "carry-then-visit";
  line_rig(s, 6, 1, 1, 1);
  s.rig.cables.stiffness_N_per_m = 18148.5;  // for the schedule's sag
  for (double x : {0.0, 2.0}) {
    CafeSpec c;
    c.id = x == 0 ? "A" : "B";
    c.position_m = x;
    s.cafes.push_back(c);
  }
  TaskSpec carry;
  carry.id = "carry";
  carry.kind = TaskKind::carry;
  carry.crew = 2;
  carry.separation_m = 2;
  carry.position_m = 1;
  carry.to_m = 3;
  carry.duration_s = 1;
  carry.place_duration_s = 1;
  s.tasks.push_back(carry);
  TaskSpec visit;
  visit.id = "visit";
  visit.position_m = 4;
  visit.duration_s = 1;
  visit.cafes = {1};
  s.tasks.push_back(visit);
  // the workload bound of the scenario as it stands, and a verified plan of that makespan with status optimal
  auto bound_and_optimum = [&](double expected_s) {
    const engine::CompileResult cr = engine::compile(s, 0);
    REQUIRE_FALSE(cr.infeasible);
    CHECK(engine::workload_bound(cr.problem) == Approx(expected_s));
    const PlanResult r = plan_with_effort(s, 0.01);
    REQUIRE(r.status == PlanStatus::optimal);
    CHECK(r.makespan_s == Approx(expected_s));
    CHECK(verify_schedule(s, build_schedule(s, r)).empty());
  };
  // counting a leg to 4 would claim 6 s
  bound_and_optimum(5.0);
  // one more visit for B, at 5: a leg of at least the switch time (1 s) and 1 s there: 7 s
  TaskSpec next = visit;
  next.id = "next";
  next.position_m = 5;
  s.tasks.push_back(next);
  bound_and_optimum(7.0);
  s.tasks.pop_back();
  // without the carry B must go to 4 (a leg of 2 m): its 1 s there and 2 s of travel
  s.tasks.erase(s.tasks.begin());
  const engine::CompileResult cr2 = engine::compile(s, 0);
  REQUIRE_FALSE(cr2.infeasible);
  CHECK(engine::workload_bound(cr2.problem) == Approx(3.0));
}

TEST_CASE("the assignment relaxation: the members of a crew stand in neighbouring CAFEs' ranges", "[bounds]") {
  // CAFEs at 0 and 6 on a 6 m line (gap 1, speed 1): a crew visit with slots 2 and 4 (1 s) and
  // three tasks of 3 s at 6 that only the right CAFE can reach. Split freely, the left one would
  // walk to 4 and do both dwells (6 s) while the right one stays (9 s); but the right one is the
  // right member, so it also walks to 4: 2 + 9 s
  Scenario s;
  s.name = "crew-ranges";
  line_rig(s, 6, 1, 1, 0);
  cafes_at(s, {0, 6});
  crew_visit(s, 3, 2, 1);
  visits(s, 6, 3, 3);
  const engine::CompileResult cr = engine::compile(s, 0);
  REQUIRE_FALSE(cr.infeasible);
  CHECK(engine::assignment_bound(cr.problem) == Approx(11.0));
  // the optimum: the right CAFE does its 9 s, walks 2 m and works 1 s with the left one
  const double opt = brute::optimum_makespan(s, 60);
  CHECK(opt == Approx(12.0));
  for (const auto& [name, value] : test::bound_parts(cr.problem)) {
    INFO(name << " bound " << value);
    CHECK(value <= opt + 1e-9);
  }
}

TEST_CASE("the assignment relaxation: a crew one CAFE covers alone needs a neighbour that reaches a slot", "[bounds]") {
  // CAFEs A, B, C (ids c0, c5, c10) at 0, 5, 10 on a 10 m line (gap 1, speed 1): a crew visit
  // with slots 6 and 8 (1 s), 6 s of work at 0 (only A reaches it) and 9 s at 10 (only C). B covers
  // both slots alone, so A must reach 6 (6 m and its 6 s: 12 s, with a dwell 13 s) or C must reach
  // 8 (2 m and its 9 s): the bound is 11 s, where splitting the crew into halves B does both of
  // gives 9 s
  Scenario s;
  s.name = "crew-neighbour";
  line_rig(s, 10, 1, 1, 0);
  s.rig.cables.stiffness_N_per_m = 18148.5;  // for the schedule's sag
  cafes_at(s, {0, 5, 10});
  crew_visit(s, 7, 2, 1);
  visits(s, 0, 2, 3);
  visits(s, 10, 3, 3);
  const engine::CompileResult cr = engine::compile(s, 0);
  REQUIRE_FALSE(cr.infeasible);
  const double bound = engine::assignment_bound(cr.problem);
  CHECK(bound == Approx(11.0));
  // a schedule: C does its 9 s, walks to 8 and works with B: 12 s (the brute-force search of
  // tests/support finds no shorter one, in about a minute: too long for this suite)
  const PlanResult r = plan_with_effort(s, 0.05);
  REQUIRE((r.status == PlanStatus::optimal || r.status == PlanStatus::feasible));
  CHECK(verify_schedule(s, build_schedule(s, r)).empty());
  CHECK(r.makespan_s >= bound - 1e-9);
  CHECK(r.lower_bound_s <= r.makespan_s + 1e-9);
}

TEST_CASE("a CAFE with nothing to do need not become ready: no bound counts its ready time", "[bounds]") {
  // three CAFEs, two of them ready only at 20 s, and one task of 3 s at the first one's start
  Scenario s;
  s.name = "late-cafes";
  line_rig(s, 6, 1, 1, 1);
  cafes_at(s, {0, 2, 4});
  s.cafes[1].ready_s = s.cafes[2].ready_s = 20;
  visits(s, 0, 1, 3);
  const double opt = brute::optimum_makespan(s, 60);
  REQUIRE(opt == Approx(3.0));
  const test::NamedBounds parts = test::bound_parts(s);
  REQUIRE_FALSE(parts.empty());
  for (const auto& [name, value] : parts) {
    INFO(name << " bound " << value);
    CHECK(value <= opt + 1e-9);
  }
  const PlanResult r = plan_with_effort(s, 0.01);
  CHECK(r.status == PlanStatus::optimal);
  CHECK(r.makespan_s == Approx(3.0));
  CHECK(r.lower_bound_s == Approx(3.0));
}

TEST_CASE("QCSP: no lower bound exceeds a published optimum", "[bounds][qcsp]") {
  // left out: the eleven files whose published optimum belongs to another instance, and
  // A/n040_q2_04, whose published 505 is below what two cranes can do at all (the argument is
  // in data/benchmarks/qcsp/README.md; the bound says 506)
  std::ifstream csv(test::source_path("data/benchmarks/qcsp/best_known.csv"));
  std::string line;
  std::getline(csv, line);
  int compared = 0, reached = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string tok; std::getline(ss, tok, ',');) f.push_back(tok);
    const std::string file = f[0];
    if (file.rfind("B/n050_", 0) == 0 || file == "A/n020_q2_10.txt" || file == "A/n030_q2_05.txt" ||
        file == "A/n040_q2_04.txt")
      continue;
    const double best = std::stod(f[7]);
    const Scenario sc = qcsp::to_scenario(qcsp::read_instance(test::source_path("data/benchmarks/qcsp/" + file)), file);
    const engine::CompileResult cr = engine::compile(sc, 0);
    REQUIRE_FALSE(cr.infeasible);
    const test::NamedBounds parts = test::bound_parts(cr.problem);
    for (const auto& [name, value] : parts) {
      INFO(file << ": " << name << " bound " << value << ", published optimum " << best);
      CHECK(value <= best + 1e-9);
    }
    ++compared;
    if (parts.back().second >= best - 1e-9) ++reached;
  }
  CHECK(compared == 172);
  INFO("the bound reaches the optimum on " << reached);
  CHECK(reached > 0);
}
