// The planner as a library component: cancellation (PlanOptions::terminate), progress
// ticks, warm starts that no longer fit, reentrancy, the deterministic work limit, and
// searches side by side (PlanOptions::threads).
#include <catch2/catch.hpp>

#include <atomic>
#include <thread>

#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/qcsp_instance.hpp"

using namespace cafes;

namespace {

Scenario greenhouse() { return load_scenario_file(test::source_path("data/scenarios/greenhouse-40m.json")); }

void require_verified(const Scenario& sc, const PlanResult& r) {
  REQUIRE((r.status == PlanStatus::feasible || r.status == PlanStatus::optimal));
  const auto vs = verify_schedule(sc, build_schedule(sc, r));
  for (const Violation& v : vs) UNSCOPED_INFO(v.rule << " " << v.cafe << " " << v.task << ": " << v.message);
  CHECK(vs.empty());
}

}  // namespace

TEST_CASE("the termination condition stops the search with the best schedule so far", "[plan][anytime]") {
  const Scenario sc = greenhouse();
  PlanOptions opt;
  opt.time_limit_s = 600;
  std::atomic<int> polls{0};
  opt.terminate = [&] { return ++polls > 2000; };
  const PlanResult r = plan(sc, opt);
  CHECK(r.stopped == StopReason::cancelled);
  CHECK(polls.load() > 2000);
  require_verified(sc, r);
  // cancelled before anything could be searched: still the first schedule, never none
  opt.terminate = [] { return true; };
  const PlanResult first = plan(sc, opt);
  CHECK(first.stopped == StopReason::cancelled);
  require_verified(sc, first);
  CHECK(first.evaluations <= 2 + 4);  // the first start, and at most 4 rounds making its order its start order
}

TEST_CASE("progress is reported while the search runs, against the limit", "[plan][anytime]") {
  const Scenario sc = greenhouse();
  PlanOptions opt;
  opt.time_limit_s = 600;
  opt.progress_interval_s = 0.01;
  std::vector<PlanProgress> seen;
  opt.on_progress = [&](const PlanProgress& p) { seen.push_back(p); };
  std::atomic<int> polls{0};
  opt.terminate = [&] { return ++polls > 20000; };
  const PlanResult r = plan(sc, opt);
  REQUIRE(seen.size() >= 2);
  for (std::size_t k = 1; k < seen.size(); ++k) {
    CHECK(seen[k].elapsed_s >= seen[k - 1].elapsed_s);
    CHECK(seen[k].best_makespan_s <= seen[k - 1].best_makespan_s);
    CHECK(seen[k].evaluations >= seen[k - 1].evaluations);
    CHECK(seen[k].time_limit_s == 600);
  }
  // the result may be a schedule of the same makespan (within 1e-12, the search's tie) that is
  // better by its tie-breaks, which is not reported again
  CHECK(seen.back().best_makespan_s >= r.makespan_s * (1 - 1e-12));
}

TEST_CASE("a warm start is repaired when tasks and CAFEs are gone, and never loses", "[plan][anytime]") {
  const Scenario sc = greenhouse();
  PlanOptions opt;
  opt.time_limit_s = 600;
  opt.effort = 0.05;
  const PlanResult first = plan(sc, opt);
  require_verified(sc, first);
  const Schedule sched = build_schedule(sc, first);
  const WarmStart warm = warm_start_from(sched);
  REQUIRE(warm.cafes.size() == sc.cafes.size());

  SECTION("the same problem: the warm start keeps every CAFE's sequence, and its schedule comes back exactly") {
    // the sequences, not the interleaving of the search's priority list: the schedule they give
    // may be timed differently from the one they came from, but re-planning from it changes nothing
    auto sequences = [&](const PlanResult& r) {
      std::vector<std::vector<std::string>> out;
      for (const WarmStart::Cafe& c : warm_start_from(build_schedule(sc, r)).cafes) out.push_back(c.tasks);
      return out;
    };
    PlanOptions again = opt;
    again.warm_start = warm;
    again.terminate = [] { return true; };  // only the warm start's own evaluation
    const PlanResult r = plan(sc, again);
    require_verified(sc, r);
    CHECK(sequences(r) == sequences(first));
    again.warm_start = warm_start_from(build_schedule(sc, r));
    const PlanResult r2 = plan(sc, again);
    CHECK(sequences(r2) == sequences(r));
    CHECK(r2.makespan_s == r.makespan_s);
    REQUIRE(r2.commands.size() == r.commands.size());
    for (std::size_t c = 0; c < r.commands.size(); ++c) {
      REQUIRE(r2.commands[c].size() == r.commands[c].size());
      for (std::size_t k = 0; k < r.commands[c].size(); ++k) {
        CHECK(r2.commands[c][k].t_s == r.commands[c][k].t_s);
        CHECK(r2.commands[c][k].clamp == r.commands[c][k].clamp);
      }
    }
  }
  SECTION("half the tasks done, one CAFE taken off the line, the others moved on") {
    Scenario rest = sc;
    rest.tasks.clear();
    std::vector<int> new_index(sc.tasks.size(), -1);
    for (std::size_t j = 0; j < sc.tasks.size(); ++j)
      if (j % 2 == 1 || !sc.tasks[j].cafes.empty()) {
        new_index[j] = static_cast<int>(rest.tasks.size());
        rest.tasks.push_back(sc.tasks[j]);
      }
    const int gone = 5;
    rest.cafes.erase(rest.cafes.begin() + gone);
    for (TaskSpec& t : rest.tasks) {
      std::vector<int> after;
      for (int q : t.after)
        if (new_index[q] >= 0) after.push_back(new_index[q]);
      t.after = after;
      // named CAFEs shift down past the removed one; a task named for it goes to any
      std::vector<int> named;
      for (int c : t.cafes)
        if (c != gone) named.push_back(c > gone ? c - 1 : c);
      if (named.size() != t.cafes.size()) named.clear();
      t.cafes = named;
    }
    for (CafeSpec& c : rest.cafes) c.ready_s = 12.5;
    PlanOptions re = opt;
    re.warm_start = warm;  // lists a removed CAFE and tasks that are done
    re.effort = 0.01;
    const PlanResult r = plan(rest, re);
    require_verified(rest, r);
    // and the warm start's own schedule is never lost
    PlanOptions only = re;
    only.terminate = [] { return true; };
    const PlanResult w = plan(rest, only);
    require_verified(rest, w);
    CHECK(r.makespan_s <= w.makespan_s + 1e-9);
  }
}

TEST_CASE("plan() is reentrant: threads planning at once get what one thread gets", "[plan][anytime]") {
  const Scenario a = greenhouse();
  const Scenario b = load_scenario_file(test::source_path("data/scenarios/mixed-mode-lab.json"));
  PlanOptions opt;
  opt.time_limit_s = 600;
  opt.effort = 0.02;
  const PlanResult ra = plan(a, opt), rb = plan(b, opt);
  PlanResult ta, tb, tc;
  std::thread t1([&] { ta = plan(a, opt); }), t2([&] { tb = plan(b, opt); }), t3([&] { tc = plan(a, opt); });
  t1.join();
  t2.join();
  t3.join();
  CHECK(ta.makespan_s == ra.makespan_s);
  CHECK(tc.makespan_s == ra.makespan_s);
  CHECK(tb.makespan_s == rb.makespan_s);
  CHECK(ta.evaluations == ra.evaluations);
}

TEST_CASE("searches side by side: never worse than the first alone, the same on every run", "[plan][anytime]") {
  const Scenario sc = greenhouse();
  PlanOptions opt;
  opt.time_limit_s = 600;
  opt.effort = 0.05;
  const PlanResult one = plan(sc, opt);
  opt.threads = 2;
  opt.progress_interval_s = 0.01;
  std::vector<std::thread::id> callers;
  opt.on_progress = [&](const PlanProgress&) { callers.push_back(std::this_thread::get_id()); };
  const PlanResult two = plan(sc, opt);
  require_verified(sc, two);
  // the first search is the single one (same stream, same work): the portfolio can only add
  CHECK(two.makespan_s <= one.makespan_s + 1e-9);
  CHECK(two.evaluations > one.evaluations);
  CHECK(one.searches == 1);
  CHECK(one.best_search == 0);
  CHECK(two.searches == 2);
  CHECK((two.best_search == 0 || two.best_search == 1));
  if (two.best_search == 0) CHECK(two.makespan_s == one.makespan_s);  // then it is the single search's schedule
  // progress only on the calling thread
  REQUIRE(!callers.empty());
  for (const std::thread::id& id : callers) CHECK(id == std::this_thread::get_id());
  // under the work limit the result does not depend on which search ran when
  const PlanResult again = plan(sc, opt);
  CHECK(again.makespan_s == two.makespan_s);
  REQUIRE(again.tasks.size() == two.tasks.size());
  for (std::size_t j = 0; j < two.tasks.size(); ++j) CHECK(again.tasks[j].start_s == two.tasks[j].start_s);
  CHECK(again.evaluations == two.evaluations);
  // one search per thread, at least one and at most kMaxPlanThreads
  for (int bad : {0, -1, kMaxPlanThreads + 1}) {
    opt.threads = bad;
    CHECK_THROWS_AS(plan(sc, opt), std::invalid_argument);
  }
}

TEST_CASE("a search that proves its best optimal stops the others", "[plan][anytime][qcsp]") {
  // the first search's exact mode proves this instance (from 0.3 of the limit on); the other
  // search, without it, would run to the limit
  const std::string name = "A/n010_q2_04.txt";
  const Scenario sc = qcsp::to_scenario(qcsp::read_instance(test::source_path("data/benchmarks/qcsp/" + name)), name);
  PlanOptions opt;
  opt.time_limit_s = 4;
  opt.threads = 2;
  const PlanResult r = plan(sc, opt);
  INFO(to_string(r.status) << " after " << r.elapsed_s << " s");
  CHECK(r.status == PlanStatus::optimal);
  CHECK(r.stopped == StopReason::optimal);
  CHECK(r.elapsed_s < 0.9 * opt.time_limit_s);
  CHECK(r.makespan_s == Approx(510).margin(1e-9));  // data/benchmarks/qcsp/best_known.csv
}
