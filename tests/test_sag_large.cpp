// The elastic model at scale: 1,000 CAFEs on a 200 m line with supports.
#include <catch2/catch.hpp>

#include <cmath>

#include "cafes/models/sag.hpp"
#include "tests/support/sag_test_util.hpp"

namespace {
std::vector<cafes::PointLoad> even(double span, int n) {
  std::vector<cafes::PointLoad> loads;
  for (int i = 1; i <= n; ++i) loads.push_back({span * i / (n + 1), 1.4});
  return loads;
}
}  // namespace

TEST_CASE("1000 CAFEs on a taut 200 m line match the closed form within 0.1 %", "[sag][large]") {
  // Taut regime, no self-weight: the cable's stretch changes the tension by < 0.05 %,
  // so z = M/H with H = count·pretension applies.
  nlohmann::json j = cafes::test::lab_rig_json();
  j["span_m"] = 200.0;
  j["travel_m"] = {0.0, 200.0};
  j["sag_model"] = "elastic";
  j["supports_m"] = nlohmann::json::array();
  for (int i = 1; i < 40; ++i) j["supports_m"].push_back(5.0 * i);
  j["cables"]["pretension_N"] = 3000.0;
  j["cables"]["EA_N"] = 60000.0;
  j["cables"]["breaking_load_N"] = 9000.0;
  const cafes::Rig rig = cafes::test::rig_of(j);
  const auto loads = even(200.0, 1000);
  const cafes::SagResult r = cafes::solve_sag_elastic(rig, loads);
  REQUIRE(r.converged);
  double worst = 0;
  for (std::size_t k = 0; k < loads.size(); ++k) {
    const double oracle = cafes::taut_string_sag(rig, loads, loads[k].position_m);
    if (oracle == 0) continue;
    worst = std::max(worst, std::abs(r.sag_m[k] - oracle) / oracle);
  }
  CHECK(worst < 1e-3);
  // Each of the 40 spans carries its 25 CAFEs: about 25·P·5 m/(8H) at midspan.
  CHECK(r.max_sag_m == Approx(25 * 1.4 * 9.81 * 5.0 / (8 * 6 * 3000.0)).epsilon(0.05));
  CHECK(r.support_load_total_N.size() == 39);
}

TEST_CASE("the benchmark line: 1000 CAFEs with self-weight, steel rope", "[sag][large]") {
  const cafes::Rig rig = cafes::load_rig_file(cafes::test::source_path("data/rigs/line-200m.json"));
  const auto loads = even(rig.span_m, 1000);
  const cafes::SagResult r = cafes::solve_sag(rig, loads);
  REQUIRE(r.converged);
  // With the tension each span actually carries, the closed form holds at every CAFE
  // (the nodes shift by the cable's stretch: well below 0.1 %).
  cafes::Rig no_weight = rig;
  no_weight.cables.mass_per_m_kg = 0;
  const cafes::SagResult r0 = cafes::solve_sag(no_weight, loads);
  double worst = 0;
  for (std::size_t k = 0; k < loads.size(); ++k) {
    const std::size_t i = static_cast<std::size_t>(
        std::lower_bound(r0.node_position_m.begin(), r0.node_position_m.end(), loads[k].position_m - 1e-9) -
        r0.node_position_m.begin());
    if (r0.node_sag_m[i] == 0) continue;
    const double dx = r0.node_position_m[i + 1] - r0.node_position_m[i];
    const double H = r0.segment_tension_total_N[i] * dx / std::hypot(dx, r0.node_sag_m[i + 1] - r0.node_sag_m[i]);
    const double oracle = cafes::taut_string_sag(no_weight, loads, loads[k].position_m, H);
    worst = std::max(worst, std::abs(r0.sag_m[k] - oracle) / oracle);
  }
  CHECK(worst < 1e-3);
  // Self-weight adds about w·S²/(8H) at midspan of a 5 m span (w = 6·0.033·9.81 N/m).
  const double H = 6 * 2000.0;
  CHECK(r.max_sag_m - r0.max_sag_m == Approx(6 * 0.033 * 9.81 * 25 / (8 * H)).epsilon(0.1));
  // Vertical balance: the 39 supports carry everything but the outer halves of the two
  // end spans, i.e. 39/40 of all CAFEs and cable (the spans are alike).
  double on_supports = 0;
  for (double f : r.support_load_total_N) on_supports += f;
  const double total = 1000 * 1.4 * 9.81 + 6 * 0.033 * 9.81 * 200;
  CHECK(on_supports == Approx(total * 39.0 / 40.0).epsilon(0.01));
}
