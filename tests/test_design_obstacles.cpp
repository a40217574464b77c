// Obstacles a cable cannot pass (`"blocks": "line"`): the line placement never puts a
// line inside a banned band, still covers every bed point some allowed line reaches with
// the fewest lines (checked against an exact dynamic programme over sampled points and
// positions), and the design reports the bed area it loses — compared with the area of
// the bands no line reaches, computed by hand.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/core/splitmix64.hpp"
#include "cafes/planner/design/coverage.hpp"
#include "cafes/planner/design/design.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "tests/support/cli_util.hpp"

using nlohmann::json;
using Interval = std::pair<double, double>;

namespace {

bool inside_open(const std::vector<Interval>& bans, double y) {
  return std::any_of(bans.begin(), bans.end(), [&](const Interval& b) { return b.first < y && y < b.second; });
}

/// Fewest bands of half-width r, centred on allowed positions (a fine grid plus the bans'
/// ends), that cover every sampled point some allowed position reaches: shortest path
/// over "the first j points are covered" (each position covers a contiguous run).
std::size_t fewest_by_dp(const std::vector<double>& points, const std::vector<double>& positions, double r) {
  const std::size_t n = points.size();
  std::vector<std::size_t> best(n + 1, std::numeric_limits<std::size_t>::max());
  best[0] = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (best[j] == std::numeric_limits<std::size_t>::max()) continue;
    for (double c : positions) {
      if (std::abs(points[j] - c) > r + 1e-9) continue;
      std::size_t k = j;
      while (k < n && std::abs(points[k] - c) <= r + 1e-9) ++k;
      best[k] = std::min(best[k], best[j] + 1);
    }
  }
  return best[n];
}

}  // namespace

TEST_CASE("line placement with banned bands: none inside a ban, every reachable point covered, fewest lines",
          "[coverage][obstacles]") {
  const std::uint64_t seed = GENERATE(range(1, 41));
  cafes::SplitMix64 rng{seed};
  const double r = 0.6, W = rng.uniform(6, 12);
  std::vector<Interval> extents, bans = {{-INFINITY, 0.0}, {W, INFINITY}};
  for (double y = rng.uniform(0, 0.5); y < W - 0.3;) {
    const double h = std::min(rng.uniform(0.2, 1.5), W - y);
    extents.emplace_back(y, y + h);
    y += h + rng.uniform(0.1, 1.5);
  }
  const int n_bans = static_cast<int>(rng.below(4));
  for (int k = 0; k < n_bans; ++k) {
    const double lo = rng.uniform(-0.2, W), w = rng.uniform(0.05, 2.0);
    bans.emplace_back(lo, lo + w);
  }
  INFO("seed " << seed);
  const std::vector<double> lines = cafes::place_lines(extents, r, bans);
  for (double y : lines) CHECK_FALSE(inside_open(bans, y));
  CHECK(std::is_sorted(lines.begin(), lines.end()));

  // Sampled bed points, and the positions a line may take.
  std::vector<double> positions;
  for (double y = 0; y <= W; y += 0.002) {
    if (!inside_open(bans, y)) positions.push_back(y);
  }
  for (const Interval& b : bans) {
    for (double e : {b.first, b.second}) {
      if (std::isfinite(e) && e >= 0 && e <= W && !inside_open(bans, e)) positions.push_back(e);
    }
  }
  std::vector<double> reachable;
  for (const Interval& e : extents) {
    for (double y = e.first; y <= e.second + 1e-12; y += 0.01) {
      const bool reached = std::any_of(positions.begin(), positions.end(), [&](double c) { return std::abs(y - c) <= r; });
      const bool covered = std::any_of(lines.begin(), lines.end(), [&](double c) { return std::abs(y - c) <= r + 1e-9; });
      CHECK(covered == reached);  // covered exactly where some allowed line reaches
      if (reached) reachable.push_back(y);
    }
  }
  std::sort(reachable.begin(), reachable.end());
  CHECK(lines.size() <= fewest_by_dp(reachable, positions, r));
}

TEST_CASE("unreachable band: the middle of a ban wider than two reaches", "[coverage][obstacles]") {
  CHECK_FALSE(cafes::unreachable_band(1.0, 2.0, 0.6));
  const auto b = cafes::unreachable_band(1.0, 3.0, 0.6);
  REQUIRE(b);
  CHECK(b->first == Approx(1.6));
  CHECK(b->second == Approx(2.4));
}

namespace {

/// Three 30 m beds, 1 m wide, at y = 0.5–1.5, 2.5–3.5, 4.5–5.5 of a 6 m house, and `obstacles`.
cafes::Greenhouse house_with(const json& obstacles, const json& options = json::object()) {
  json g = json::parse(cafes::test::read_file(cafes::test::source_path("data/greenhouses/venlo-50x12.json")));
  g["name"] = "walled";
  g["length_m"] = 32;
  g["width_m"] = 6;
  g["beds"] = json::array();
  for (int k = 0; k < 3; ++k) {
    const double y = 0.5 + 2.0 * k;
    g["beds"].push_back({{"id", "bed-" + std::to_string(k + 1)}, {"polygon_m", {{1, y}, {31, y}, {31, y + 1}, {1, y + 1}}}});
  }
  g["obstacles"] = obstacles;
  g["posts_x_m"] = json::array();
  for (int x = 0; x <= 32; x += 4) g["posts_x_m"].push_back(x);
  g["work"] = {{"tasks_per_m2_per_day", 2}, {"task_duration_s", 20}, {"shift_s", 28800}};
  g["options"] = options;
  return cafes::greenhouse_from_json(cafes::JsonView(g, "walled.json"));
}

}  // namespace

TEST_CASE("design: no line crosses a line obstacle, the beds it keeps out of reach are reported",
          "[design][obstacles]") {
  // A row of columns (blocks: line) along the middle of bed-2, 0.1 m wide: the line moves
  // just off it (to its edge plus the clearance) and still reaches the whole bed (reach
  // 0.6 m, bed 1 m: any line within 0.1 m of the bed's centre line).
  const cafes::Greenhouse columns = house_with(
      {{{"id", "columns"}, {"blocks", "line"}, {"polygon_m", {{1, 2.95}, {31, 2.95}, {31, 3.05}, {1, 3.05}}}}});
  const cafes::DesignResult a = cafes::design_greenhouse(columns);
  REQUIRE(a.feasible);
  REQUIRE(a.lines.size() == 3);
  const double gap = columns.limits.min_gap_m;
  for (const auto& l : a.lines) CHECK_FALSE((l.y_m > 2.95 - gap && l.y_m < 3.05 + gap));
  CHECK(std::abs(a.lines[1].y_m - 3.0) == Approx(0.05 + gap));
  CHECK(a.lost_coverage.empty());
  CHECK(a.covered_area_m2 == Approx(a.bed_area_m2).epsilon(1e-9));

  // The same strip as a heater (blocks: work): the line stays on the bed's centre line.
  const cafes::DesignResult b = cafes::design_greenhouse(
      house_with({{{"id", "heater"}, {"polygon_m", {{1, 2.9}, {31, 2.9}, {31, 3.1}, {1, 3.1}}}}}));
  REQUIRE(b.lines.size() == 3);
  CHECK(b.lines[1].y_m == Approx(3.0));

  // A block of wall at the gable end, past the beds (x 31.5–32), over y 2.0–4.0: it takes
  // no bed area, but a cable runs the house's length, so no line lies within y 2.0–4.0
  // and y in (2.0 − gap + 0.6, 4.0 + gap − 0.6) is out of reach: bed-2 loses 30 m × that
  // band. (A line obstacle over a bed is not worked either: it would remove that bed area.)
  const cafes::DesignResult c =
      cafes::design_greenhouse(house_with({{{"id", "wall"}, {"blocks", "line"},
                                            {"polygon_m", {{31.5, 2.0}, {32, 2.0}, {32, 4.0}, {31.5, 4.0}}}}}));
  CHECK(c.bed_area_m2 == Approx(90).epsilon(1e-9));
  for (const auto& l : c.lines) CHECK_FALSE((l.y_m > 2.0 - gap && l.y_m < 4.0 + gap));
  REQUIRE(c.lost_coverage.size() == 1);
  const cafes::CoverageLoss& loss = c.lost_coverage[0];
  CHECK(loss.bed == "bed-2");
  CHECK(loss.obstacles == std::vector<std::string>{"wall"});
  CHECK(loss.y_from_m == Approx(2.0 - gap + 0.6));
  CHECK(loss.y_to_m == Approx(4.0 + gap - 0.6));
  CHECK(loss.area_m2 == Approx(30 * (loss.y_to_m - loss.y_from_m)).epsilon(1e-9));
  // Every other bed point is reached: exactly the lost area is missing.
  CHECK(c.covered_area_m2 == Approx(c.bed_area_m2 - loss.area_m2).epsilon(1e-6));
}

TEST_CASE("a fixed line position inside a line obstacle's band is refused with its path", "[design][obstacles]") {
  const json wall = {{{"id", "wall"}, {"blocks", "line"}, {"polygon_m", {{0, 2.9}, {32, 2.9}, {32, 3.1}, {0, 3.1}}}}};
  try {
    house_with(wall, {{"lines_y_m", {1.0, 3.0, 5.0}}});
    FAIL("accepted a line through the wall");
  } catch (const cafes::InputError& e) {
    CHECK(std::string(e.what()).find("$.options.lines_y_m[1]") != std::string::npos);
    CHECK(std::string(e.what()).find("wall") != std::string::npos);
  }
  try {
    house_with({{{"id", "wall"}, {"blocks", "beam"}, {"polygon_m", {{0, 2.9}, {32, 2.9}, {32, 3.1}, {0, 3.1}}}}});
    FAIL("accepted blocks: beam");
  } catch (const cafes::InputError& e) {
    CHECK(std::string(e.what()).find("$.obstacles[0].blocks") != std::string::npos);
  }
  CHECK_NOTHROW(house_with(wall, {{"lines_y_m", {1.0, 2.5, 5.0}}}));
}
