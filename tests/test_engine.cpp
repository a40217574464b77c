// The planner's optimisation engine: evaluators against independent references,
// bounds, infeasibility answers, determinism.
#include <catch2/catch.hpp>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "tests/support/large_scenario.hpp"
#include "tests/support/plan_check.hpp"
#include "tests/support/qcsp_instance.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/core/splitmix64.hpp"
#include "cafes/planner/motion/engine/problem.hpp"
#include "cafes/planner/motion/engine/search.hpp"
#include "cafes/planner/motion/engine/two_pass.hpp"
#include "cafes/planner/motion/engine/uds.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "tests/support/brute_force.hpp"
#include "tests/support/cli_util.hpp"

using namespace cafes;

namespace {

struct Known {
  double best, uni;
};

std::map<std::string, Known> known_optima() {
  std::ifstream csv(test::source_path("data/benchmarks/qcsp/best_known.csv"));
  std::map<std::string, Known> out;
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string tok; std::getline(ss, tok, ',');) f.push_back(tok);
    out[f[0]] = {std::stod(f[7]), std::stod(f[8])};
  }
  return out;
}

Scenario line_rig_scenario(int n_cafes, double speed, double switch_s, double delay_s) {
  Scenario s;
  s.name = "t";
  s.rig.travel_min_m = 0;
  s.rig.travel_max_m = 10;
  s.rig.span_m = 10;
  s.rig.min_gap_m = 1;
  s.rig.drive.speed_mps = speed;
  s.rig.drive.max_clamped.reset();
  s.rig.clamp.switch_time_s = switch_s;
  s.rig.clamp.engage_delay_s = delay_s;
  for (int c = 0; c < n_cafes; ++c) {
    CafeSpec cs;
    cs.id = "c" + std::to_string(c);
    cs.position_m = 1 + 3 * c;
    s.cafes.push_back(cs);
  }
  return s;
}

TaskSpec visit(const std::string& id, double x, double d) {
  TaskSpec t;
  t.id = id;
  t.position_m = x;
  t.duration_s = d;
  return t;
}

}  // namespace

TEST_CASE("the unidirectional evaluator reproduces the reference on QCSP n = 10", "[engine][qcsp]") {
  const auto known = known_optima();
  for (int k = 1; k <= 10; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "A/n010_q2_%02d.txt", k);
    const qcsp::Instance inst = qcsp::read_instance(test::source_path(std::string("data/benchmarks/qcsp/") + name));
    const Scenario sc = qcsp::to_scenario(inst, name);
    const engine::CompileResult cr = engine::compile(sc, 0);
    REQUIRE_FALSE(cr.infeasible);
    engine::Uds uds(cr.problem);
    double best = 1e300;
    std::vector<int> a(inst.n, 0);
    for (;;) {
      for (bool up : {true, false}) {
        const double m = uds.evaluate(a, up);
        const double ref = brute::uds_evaluate(inst, a, up);
        // same value for every single assignment and direction (or both infeasible); with every
        // `after` pair in one bay, infeasible exactly when such a pair is crossed
        bool crossed = false;
        for (int j = 0; j < inst.n; ++j) crossed = crossed || uds.crosses_after(a, up, j);
        REQUIRE(crossed == (ref < 0));
        if (ref < 0)
          REQUIRE(std::isinf(m));
        else
          REQUIRE(m == Approx(ref).margin(1e-9));
        best = std::min(best, m);
      }
      if (!brute::next_assignment(inst, a)) break;
    }
    INFO(name);
    CHECK(best == known.at(name).uni);
    CHECK(brute::uds_best(inst) == known.at(name).uni);
  }
}

TEST_CASE("the unidirectional evaluator, and the two-pass one with every task in the first pass, reproduce the "
          "reference with precedences across bays",
          "[engine][qcsp]") {
  // random tiny instances whose `after` pairs also join tasks at different bays (so that the
  // evaluator's key order can be wrong and its arc search must decide), every assignment and
  // direction
  SplitMix64 g{11};
  long long feasible = 0, infeasible = 0;
  for (int trial = 0; trial < 40; ++trial) {
    qcsp::Instance inst;
    inst.n = 7;
    inst.bays = 6;
    inst.cranes = 2 + g.below(2);
    inst.safety = g.below(2);
    for (int i = 0; i < inst.n; ++i) {
      inst.p.push_back(1 + g.below(20));
      inst.bay.push_back(1 + g.below(inst.bays));
    }
    for (int k = 0; k < inst.cranes; ++k) {
      inst.ready.push_back(g.below(4));
      inst.start.push_back(1 + k * (inst.safety + 1));
    }
    for (int e = 0; e < 4; ++e) {
      const int a = g.below(inst.n - 1), b = a + 1 + g.below(inst.n - 1 - a);  // a before b: acyclic
      inst.phi.push_back({a, b});
    }
    const engine::CompileResult cr = engine::compile(qcsp::to_scenario(inst, "random"), 0);
    REQUIRE_FALSE(cr.infeasible);
    engine::Uds uds(cr.problem);
    engine::TwoPass two(cr.problem);
    const std::vector<char> first(inst.n, 0);
    std::vector<int> a(inst.n, 0);
    for (;;) {
      for (bool up : {true, false}) {
        const double ref = brute::uds_evaluate(inst, a, up);
        const double m = uds.evaluate(a, up), m2 = two.evaluate(a, first, up);
        INFO("trial " << trial << " up " << up);
        if (ref < 0) {
          REQUIRE(std::isinf(m));
          REQUIRE(uds.unscheduled() > 0);
          REQUIRE(std::isinf(m2));
          REQUIRE(two.unscheduled() > 0);
        } else {
          REQUIRE(m == Approx(ref).margin(1e-9));
          REQUIRE(m2 == Approx(ref).margin(1e-9));
          // a crossed pair at one position is a cycle
          for (int j = 0; j < inst.n; ++j) REQUIRE_FALSE(uds.crosses_after(a, up, j));
        }
        ++(ref < 0 ? infeasible : feasible);
      }
      if (!brute::next_assignment(inst, a)) break;
    }
  }
  // both kinds occur often
  CHECK(feasible > 1000);
  CHECK(infeasible > 1000);
}

TEST_CASE("two-pass schedules reach a bidirectional optimum no unidirectional one reaches, and none is below it",
          "[engine][qcsp][heavy]") {
  // A/n010_q2_05: proven optimum 514, best unidirectional 515. Every assignment × every choice
  // of passes × both first directions (2^21 schedules)
  const std::string name = "A/n010_q2_05.txt";
  const auto known = known_optima().at(name);
  REQUIRE(known.best < known.uni);
  const qcsp::Instance inst = qcsp::read_instance(test::source_path("data/benchmarks/qcsp/" + name));
  const engine::CompileResult cr = engine::compile(qcsp::to_scenario(inst, name), 0);
  REQUIRE_FALSE(cr.infeasible);
  engine::TwoPass two(cr.problem);
  std::vector<int> a(inst.n, 0);
  std::vector<char> pass(inst.n, 0);
  double best = 1e300;
  long long below = 0;
  do {
    for (int mask = 0; mask < (1 << inst.n); ++mask) {
      for (int j = 0; j < inst.n; ++j) pass[j] = static_cast<char>((mask >> j) & 1);
      for (bool up : {true, false}) {
        const double m = two.evaluate(a, pass, up);
        best = std::min(best, m);
        below += m < known.best - 1e-9;
      }
    }
  } while (brute::next_assignment(inst, a));
  CHECK(best == known.best);
  CHECK(below == 0);
}

TEST_CASE("with two searches the planner finds the bidirectional optimum of B/n045_q4_06", "[engine][qcsp][heavy]") {
  // published optimum 770, best unidirectional schedule 789: only a bidirectional schedule
  // reaches it (the second search's two-pass runs); deterministic by the work limit
  const std::string name = "B/n045_q4_06.txt";
  const auto known = known_optima().at(name);
  const Scenario sc = qcsp::to_scenario(qcsp::read_instance(test::source_path("data/benchmarks/qcsp/" + name)), name);
  PlanOptions opt;
  opt.time_limit_s = 600;  // a safety stop only
  opt.effort = 2;
  opt.threads = 2;
  const PlanResult r = plan(sc, opt);
  REQUIRE(r.status == PlanStatus::feasible);
  const auto bad = check::check_plan(sc, r);
  CHECK(bad.empty());
  for (const auto& b : bad) UNSCOPED_INFO(b);
  CHECK(r.makespan_s < known.uni);
  CHECK(r.makespan_s == known.best);
}

TEST_CASE("the planner lands on the optimum of QCSP n = 10 and its schedules check", "[engine][qcsp]") {
  const auto known = known_optima();
  for (int k = 1; k <= 10; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "A/n010_q2_%02d.txt", k);
    const Scenario sc =
        qcsp::to_scenario(qcsp::read_instance(test::source_path(std::string("data/benchmarks/qcsp/") + name)), name);
    PlanOptions opt;
    opt.time_limit_s = 600;  // a safety stop only: the work limit decides (sanitizer builds are slow)
    opt.effort = 0.05;
    const PlanResult r = plan(sc, opt);
    INFO(name);
    REQUIRE((r.status == PlanStatus::feasible || r.status == PlanStatus::optimal));
    const auto bad = check::check_plan(sc, r);
    CHECK(bad.empty());
    for (const auto& b : bad) UNSCOPED_INFO(b);
    // never worse than the best unidirectional schedule, never better than the proven optimum
    CHECK(r.makespan_s <= known.at(name).uni + 1e-6);
    CHECK(r.makespan_s >= known.at(name).best - 1e-6);
    CHECK(r.lower_bound_s <= known.at(name).best + 1e-9);
  }
}

TEST_CASE("infeasible problems get a typed answer naming the task", "[engine]") {
  PlanOptions opt;
  opt.time_limit_s = 600;
  opt.effort = 0.05;
  SECTION("crew larger than the CAFEs") {
    Scenario s = line_rig_scenario(2, 1, 0, 0);
    TaskSpec t = visit("lift", 5, 2);
    t.crew = 3;
    t.separation_m = 1.5;
    s.tasks.push_back(t);
    const PlanResult r = plan(s, opt);
    CHECK(r.status == PlanStatus::infeasible);
    CHECK(r.reason.find("lift") != std::string::npos);
    CHECK(r.reason.find("crew") != std::string::npos);
  }
  SECTION("cyclic precedence") {
    Scenario s = line_rig_scenario(2, 1, 0, 0);
    s.tasks = {visit("a", 2, 1), visit("b", 6, 1)};
    s.tasks[0].after = {1};
    s.tasks[1].after = {0};
    const PlanResult r = plan(s, opt);
    CHECK(r.status == PlanStatus::infeasible);
    CHECK(r.reason.find("cyclic") != std::string::npos);
  }
  SECTION("a task outside every eligible zone") {
    Scenario s = line_rig_scenario(2, 1, 0, 0);
    s.cafes[0].has_zone = true;
    s.cafes[0].zone_min_m = 0;
    s.cafes[0].zone_max_m = 3;
    s.cafes[1].has_zone = true;
    s.cafes[1].zone_min_m = 4;
    s.cafes[1].zone_max_m = 6;
    s.tasks = {visit("far", 8, 1)};
    const PlanResult r = plan(s, opt);
    CHECK(r.status == PlanStatus::infeasible);
    CHECK(r.reason.find("far") != std::string::npos);
  }
  SECTION("a due time even the bound cannot meet") {
    Scenario s = line_rig_scenario(1, 0.5, 0, 0);
    TaskSpec t = visit("late", 9, 1);
    t.due_s = 10;  // 8 m at 0.5 m/s = 16 s, then 1 s
    s.tasks = {t};
    const PlanResult r = plan(s, opt);
    CHECK(r.status == PlanStatus::infeasible);
    CHECK(r.reason.find("late") != std::string::npos);
    CHECK(r.reason.find("due") != std::string::npos);
  }
}

TEST_CASE("one CAFE: travel, engage delay, switch time and the short-move manoeuvre", "[engine]") {
  Scenario s = line_rig_scenario(1, 0.5, 1.0, 0.25);
  // 1 → 5: 8 s after the 0.25 s engage delay; dwell 2 s; then 5 → 5.2, shorter than
  // v·switch = 0.5 m: legs of ≥ 1 s each with a ≥ 1 s stop between (the cam passes
  // stationary), the fastest is d/v + 3·switch = 0.4 + 3 = 3.4 s.
  s.tasks = {visit("a", 5, 2), visit("b", 5.2, 1)};
  s.tasks[1].after = {0};
  PlanOptions opt;
  opt.time_limit_s = 600;
  opt.effort = 0.05;
  const PlanResult r = plan(s, opt);
  REQUIRE(r.status != PlanStatus::infeasible);
  CHECK(check::check_plan(s, r).empty());
  CHECK(r.tasks[0].start_s == Approx(8.25));
  // the short move d = 0.2 m: d/v + 3·switch = 0.4 + 3 = 3.4 s after the dwell ends at 10.25
  CHECK(r.tasks[1].start_s == Approx(10.25 + 3.4));
  CHECK(r.makespan_s == Approx(14.65));
}

TEST_CASE("same input and seed give the same plan", "[engine]") {
  const Scenario sc = qcsp::to_scenario(
      qcsp::read_instance(test::source_path("data/benchmarks/qcsp/B/n045_q4_03.txt")), "B/n045_q4_03.txt");
  PlanOptions opt;
  opt.time_limit_s = 600;  // a safety stop only: the work limit decides
  opt.effort = 0.1;
  const PlanResult a = plan(sc, opt), b = plan(sc, opt);
  CHECK(a.stopped == StopReason::work_limit);
  REQUIRE(a.commands.size() == b.commands.size());
  CHECK(a.makespan_s == b.makespan_s);
  CHECK(a.evaluations == b.evaluations);
  for (std::size_t c = 0; c < a.commands.size(); ++c) {
    REQUIRE(a.commands[c].size() == b.commands[c].size());
    for (std::size_t k = 0; k < a.commands[c].size(); ++k) {
      CHECK(a.commands[c][k].t_s == b.commands[c][k].t_s);
      CHECK(a.commands[c][k].clamp == b.commands[c][k].clamp);
    }
  }
}

namespace {

/// Dispatching as its definition reads (engine/search.hpp), every task of the CAFE looked at in
/// every step: the reference for dispatch_order, which searches outwards from the CAFE.
std::vector<int> dispatch_by_definition(const engine::Problem& p, const std::vector<int>& block) {
  const int m = p.n_jobs, n = p.n_cafes;
  std::vector<double> t(p.ready_s), x(p.x0_m), end(m, 0.0);
  std::vector<char> done(m, 0), blocked(n, 0);
  std::vector<int> order;
  auto member = [&](int c, int j) { return c >= block[j] && c < block[j] + p.jobs[j].crew; };
  auto est_of = [&](int j) {
    const engine::Job& job = p.jobs[j];
    double e = job.release_s;
    for (int q : job.preds) {
      if (!done[q]) return std::numeric_limits<double>::infinity();
      e = std::max(e, end[q]);
    }
    for (int i = 0; i < job.crew; ++i)
      e = std::max(e, t[block[j] + i] + p.travel_s(std::abs(job.slot_m[i] - x[block[j] + i])));
    return e;
  };
  auto take = [&](int j, double e) {
    done[j] = 1;
    end[j] = e + p.processing_s(p.jobs[j]);
    for (int i = 0; i < p.jobs[j].crew; ++i) {
      t[block[j] + i] = end[j];
      x[block[j] + i] = p.jobs[j].slot_to_m[i];
      blocked[block[j] + i] = 0;
    }
    order.push_back(j);
  };
  while (static_cast<int>(order.size()) < m) {
    int c = -1;
    for (int k = 0; k < n; ++k) {
      bool left = false;
      for (int j = 0; j < m && !left; ++j) left = !done[j] && member(k, j);
      if (!blocked[k] && left && (c < 0 || t[k] < t[c])) c = k;
    }
    if (c < 0) {
      for (int j : p.topo)
        if (!done[j] && std::isfinite(est_of(j))) {
          take(j, est_of(j));
          break;
        }
      std::fill(blocked.begin(), blocked.end(), 0);
      continue;
    }
    int best = -1;
    double be = std::numeric_limits<double>::infinity();
    for (int j = 0; j < m; ++j) {
      if (done[j] || !member(c, j)) continue;
      const double e = est_of(j);
      if (e < be - 1e-12 || (e <= be + 1e-12 && j < best)) be = e, best = j;
    }
    if (best < 0) blocked[c] = 1;
    else take(best, be);
  }
  return order;
}

}  // namespace

TEST_CASE("dispatching gives the order of its definition", "[engine]") {
  // crews, carries, releases and predecessors (the large scenario's mix), and the greenhouse demo;
  // the zone partition's blocks, a quarter of them moved to another eligible block
  std::vector<Scenario> scenarios = {load_scenario_file(test::source_path("data/scenarios/greenhouse-40m.json"))};
  for (std::uint64_t seed : {1, 2, 3})
    scenarios.push_back(scenario_from_json(JsonView(test::large_scenario_json(8, 300, seed), "large")));
  SplitMix64 g{7};
  int compared = 0;
  for (const Scenario& sc : scenarios) {
    const engine::CompileResult cr = engine::compile(sc, 0.0);
    REQUIRE_FALSE(cr.infeasible);
    const engine::Problem& p = cr.problem;
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<int> block = engine::initial_solution(p, trial % 2 == 0).block;
      for (int j = 0; j < p.n_jobs; ++j)
        if (g.next() % 4 == 0) block[j] = p.jobs[j].blocks[g.next() % p.jobs[j].blocks.size()];
      CHECK(engine::dispatch_order(p, block) == dispatch_by_definition(p, block));
      ++compared;
    }
  }
  CHECK(compared == 80);
}
