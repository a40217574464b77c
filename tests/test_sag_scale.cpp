// The scalability study as a library (models/scale.hpp).
#include <catch2/catch.hpp>

#include "cafes/models/scale.hpp"
#include "tests/support/sag_test_util.hpp"

TEST_CASE("scale study: needed pretension against the closed form, both models", "[sag][scale]") {
  // One CAFE at midspan: sag = P·S/(4·count·T) → T = P·S/(4·6·limit).
  for (const char* model : {"paper", "elastic"}) {
    INFO(model);
    // The study keeps the rig's cable (EA) at every span.
    auto rig_at = [&](double span) {
      nlohmann::json j = cafes::test::rig_json(span, model);
      j["cables"]["EA_N"] = 27222.75;
      return cafes::test::rig_of(j);
    };
    const cafes::Rig rig = rig_at(1.5);
    cafes::ScaleStudyOptions o;
    o.spans_m = {3.0, 12.0};
    o.cafe_counts = {1};
    o.pretensions_N = {200, 400, 800};
    o.max_sag_m = 0.01;
    const cafes::ScaleStudy st = cafes::run_scale_study(rig, o);
    REQUIRE(st.curves.size() == 2);
    for (const cafes::ScaleCurve& c : st.curves) {
      const double hand = 1.4 * 9.81 * c.span_m / (4 * 6 * 0.01);
      REQUIRE(c.required_pretension_N);
      CHECK(*c.required_pretension_N == Approx(hand).epsilon(0.01));
      // At the needed pretension the real model sags exactly the limit.
      CHECK(cafes::even_cafes_max_sag(rig_at(c.span_m), 1, 1.4,
                                      *c.required_pretension_N) == Approx(0.01).epsilon(0.002));
      REQUIRE(c.max_sag_m.size() == 3);
      CHECK(c.max_sag_m[1] == Approx(1.4 * 9.81 * c.span_m / (4 * 6 * 400.0)).epsilon(0.01));
      CHECK_FALSE(c.exceeds_breaking_load);
    }
    CHECK(st.sag_solves > 6);
  }
}

TEST_CASE("scale study: unreachable limits and limits met by any pretension", "[sag][scale]") {
  const cafes::Rig rig = cafes::test::rig_of(cafes::test::rig_json(1.5, "paper"));
  cafes::ScaleStudyOptions o;
  o.spans_m = {50.0};
  o.cafe_counts = {8};
  o.pretensions_N = {1000};
  o.max_sag_m = 1e-4;
  o.search_max_pretension_N = 5000;
  cafes::ScaleStudy st = cafes::run_scale_study(rig, o);
  CHECK_FALSE(st.curves[0].required_pretension_N.has_value());
  CHECK(st.curves[0].exceeds_breaking_load);  // the lab cable breaks at 7 kN
  o.spans_m = {1.0};
  o.cafe_counts = {1};
  o.max_sag_m = 5.0;  // any pretension will do
  st = cafes::run_scale_study(rig, o);
  REQUIRE(st.curves[0].required_pretension_N);
  CHECK(*st.curves[0].required_pretension_N == 1.0);
  o.cafe_counts = {0};
  CHECK_THROWS_AS(cafes::run_scale_study(rig, o), std::invalid_argument);
}
