#include <catch2/catch.hpp>

#include <random>

#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/planner/motion/plan.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/bound_parts.hpp"
#include "tests/support/cli_util.hpp"

using namespace cafes;

namespace {

/// A random small scenario on the lab rig: 1–3 CAFEs, 1–7 tasks of every kind, zones,
/// drive capacity, release times and precedence.
nlohmann::json random_scenario(std::mt19937_64& rng) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&](int n) { return static_cast<int>(std::uniform_int_distribution<int>(0, n - 1)(rng)); };
  auto round3 = [](double x) { return std::round(x * 1000) / 1000; };
  nlohmann::json rig = nlohmann::json::parse(test::read_file(test::source_path("data/rigs/epfl-1.5m.json")));
  const int caps[] = {0, 1, 2};
  const int cap = caps[pick(3)];
  rig["drive"]["max_clamped"] = cap ? nlohmann::json(cap) : nlohmann::json(nullptr);
  const int n = 1 + pick(3);
  const bool zones = n > 1 && pick(2) == 0;
  nlohmann::json cafes = nlohmann::json::array();
  const double width = 1.3 / n;
  for (int i = 0; i < n; ++i) {
    nlohmann::json c = {{"id", std::string(1, static_cast<char>('A' + i))},
                        {"position_m", round3(0.1 + width * (i + 0.5))},
                        {"length_m", 0.1}};
    if (zones) c["zone_m"] = {round3(0.1 + width * i), round3(0.1 + width * (i + 1))};
    if (pick(4) == 0) c["ready_s"] = round3(uni(0, 3));
    cafes.push_back(c);
  }
  const int m = 1 + pick(7);
  nlohmann::json tasks = nlohmann::json::array();
  for (int j = 0; j < m; ++j) {
    nlohmann::json t = {{"id", "t" + std::to_string(j)}};
    const int kind = n >= 2 && !zones ? pick(5) : 0;
    if (kind == 1) {
      t.update({{"cafes", 2}, {"separation_m", 0.2}, {"position_m", round3(uni(0.25, 1.25))},
                {"duration_s", round3(uni(1, 5))}});
    } else if (kind == 2) {
      // moves of at least 0.05 m: shorter ones than one switch time at strand speed (0.0315 m)
      // cannot be timed by a direct move
      const double a = round3(uni(0.25, 1.25));
      double b = round3(uni(0.25, 1.2));
      if (std::abs(b - a) < 0.05) b = a < 0.7 ? a + 0.05 : a - 0.05;
      t.update({{"kind", "carry"}, {"cafes", 2}, {"separation_m", 0.2}, {"position_m", a}, {"to_m", b},
                {"duration_s", round3(uni(1, 3))}, {"payload_kg", 0.3}});
    } else if (kind == 3) {
      const double a = round3(uni(0.15, 0.5));
      const double b = a < 0.3 ? round3(a + uni(0.1, 0.2)) : round3(a - uni(0.1, 0.15));
      t.update({{"kind", "mirror"}, {"cafes", 2}, {"center_m", round3(uni(0.5, 1.0))}, {"from_separation_m", a},
                {"to_separation_m", b}});
    } else {
      const int c = pick(n);
      const double lo = zones ? cafes[c]["zone_m"][0].get<double>() : 0.1;
      const double hi = zones ? cafes[c]["zone_m"][1].get<double>() : 1.4;
      t.update({{"position_m", round3(uni(lo, hi))}, {"duration_s", round3(uni(1, 5))}});
      if (zones || pick(3) == 0) t["cafe"] = cafes[c]["id"];
    }
    if (pick(4) == 0) t["release_s"] = round3(uni(0, 10));
    if (j > 0 && pick(3) == 0) t["after"] = {"t" + std::to_string(pick(j))};
    tasks.push_back(t);
  }
  return {{"format", "cafes.scenario/1"}, {"name", "random"}, {"rig", rig}, {"cafes", cafes}, {"tasks", tasks}};
}

}  // namespace

TEST_CASE("plans of random small scenarios pass the independent verifier", "[verify][random]") {
  std::mt19937_64 rng(20261212);
  int planned = 0, refused = 0;
  for (int k = 0; k < 60; ++k) {
    const nlohmann::json j = random_scenario(rng);
    INFO(j.dump());
    Scenario sc;
    try {
      sc = scenario_from_json(JsonView(j, "random"));
    } catch (const InputError&) {
      ++refused;  // e.g. a mirror whose span does not fit: the loader's business, tested elsewhere
      continue;
    } catch (const Infeasible&) {
      ++refused;
      continue;
    }
    PlanOptions po;
    po.time_limit_s = 600;  // a safety stop only: the work limit decides (sanitizer builds are slow)
    po.effort = 0.02;
    po.seed = 1;
    const PlanResult r = plan(sc, po);
    INFO("status " << to_string(r.status) << ": " << r.reason);
    REQUIRE((r.status == PlanStatus::optimal || r.status == PlanStatus::feasible));
    const Schedule s = build_schedule(sc, r);
    const auto vs = verify_schedule(sc, s);
    std::string text;
    for (const Violation& v : vs) text += v.rule + " " + v.cafe + " " + v.task + ": " + v.message + "\n";
    INFO(text);
    CHECK(vs.empty());
    // every bound held against this verified schedule's makespan (at least the optimum)
    for (const auto& [name, value] : test::bound_parts(sc, 0)) {
      INFO(name << " bound " << value << ", verified makespan " << r.makespan_s);
      CHECK(value <= r.makespan_s + 1e-9);
    }
    ++planned;
  }
  CHECK(planned >= 40);
  (void)refused;
}
