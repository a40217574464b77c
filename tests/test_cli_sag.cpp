// `cafes sag` and `cafes scale` end to end.
#include <catch2/catch.hpp>

#include <cmath>

#include "tests/support/sag_test_util.hpp"

using cafes::test::file_exists;
using cafes::test::run_cafes;
using cafes::test::source_path;
using nlohmann::json;

namespace {
const std::string kLab = source_path("data/rigs/epfl-1.5m.json");
}

TEST_CASE("cafes sag on the lab rig: the paper's 2.5 mm, in the order of --at", "[cli][sag]") {
  const std::string dir = cafes::test::temp_dir(), out = dir + "/sag.json";
  const auto r = run_cafes({"sag", kLab, "--at", "0.857,0.643", "-o", out});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(cafes::test::read_file(out));
  CHECK(j["format"] == "cafes.sag/2");
  CHECK(j["positions_m"] == json({0.857, 0.643}));
  CHECK(j["masses_kg"] == json({1.4, 1.4}));  // default 1.4 kg
  REQUIRE(j["sag_m"].size() == 2);
  CHECK(j["sag_m"][0].get<double>() == Approx(0.0025).margin(0.0002));
  CHECK(j["sag_m"][1].get<double>() == Approx(0.0025).margin(0.0002));
  CHECK(j["max_sag_m"].get<double>() == Approx(0.0025).margin(0.0002));
  CHECK(j["segment_tensions_total_N"].size() == 3);
  CHECK(j["anchor_load_total_N"].get<double>() == Approx(6 * 588.6).epsilon(0.002));
  CHECK(j["converged"] == true);
  // Readable summary on stderr.
  CHECK(r.err.find("max sag 2.50") != std::string::npos);
  CHECK(r.out.empty());
}

TEST_CASE("cafes sag: masses, payloads, stdin rig, load-case file", "[cli][sag]") {
  const std::string dir = cafes::test::temp_dir();
  // A heavier CAFE at 0.5 m: the taut string gives M(0.5)/H = (2.8·9.81·0.5·1.0/1.5)/3531.6.
  auto r = run_cafes({"sag", "-", "--at", "0.5", "--masses", "2.8"}, cafes::test::read_file(kLab));
  REQUIRE(r.exit_code == 0);
  json j = json::parse(r.out);
  CHECK(j["sag_m"][0].get<double>() == Approx(2.8 * 9.81 * 0.5 * 1.0 / 1.5 / 3531.6).epsilon(0.005));
  // The same load as a CAFE of 1.4 kg with a 1.4 kg payload.
  r = run_cafes({"sag", kLab, "--at", "0.5", "--payloads", "1.4"});
  REQUIRE(r.exit_code == 0);
  CHECK(json::parse(r.out)["sag_m"][0].get<double>() == Approx(j["sag_m"][0].get<double>()).epsilon(1e-12));
  // A load-case file.
  cafes::test::write_file(dir + "/loads.json", R"({"format": "cafes.loads/1", "cafes": [
      {"position_m": 0.5, "mass_kg": 1.4, "payload_kg": 1.4}]})");
  r = run_cafes({"sag", kLab, "--loads", dir + "/loads.json"});
  REQUIRE(r.exit_code == 0);
  CHECK(json::parse(r.out)["sag_m"][0].get<double>() == Approx(j["sag_m"][0].get<double>()).epsilon(1e-12));
  // The elastic model on a greenhouse rig with supports.
  r = run_cafes({"sag", source_path("data/rigs/greenhouse-40m.json"), "--at", "4,20,36"});
  REQUIRE(r.exit_code == 0);
  j = json::parse(r.out);
  CHECK(j["sag_model"] == "elastic");
  CHECK(j["support_loads_total_N"].size() == 4);
  // Each CAFE at midspan of an 8 m span: P·S/(4H) + w·S²/(8H), H = 6·1200 N, w = 6·0.033·9.81.
  const double H = 7200, w = 6 * 0.033 * 9.81;
  for (int i = 0; i < 3; ++i) {
    CHECK(j["sag_m"][i].get<double>() == Approx(1.4 * 9.81 * 8 / (4 * H) + w * 64 / (8 * H)).epsilon(0.02));
  }
}

TEST_CASE("cafes sag: bad options exit 2, name the option and write nothing", "[cli][sag]") {
  const std::string dir = cafes::test::temp_dir(), out = dir + "/out.json";
  struct Bad {
    std::vector<std::string> args;
    const char* names;
  };
  cafes::test::write_file(dir + "/loads.json",
                          R"({"format": "cafes.loads/1", "cafes": [{"position_m": 0.5}, {"position_m": "x"}]})");
  const std::vector<Bad> cases = {
      {{"--at", "0.5,2.0"}, "--at (value 2)"},
      {{"--at", "0"}, "--at (value 1)"},
      {{"--at", "0.5,abc"}, "--at (value 2)"},
      {{"--at", ""}, "--at"},
      {{}, "--at"},
      {{"--at", "0.5,0.7", "--masses", "1.4"}, "--masses"},
      {{"--at", "0.5", "--masses", "-1"}, "--masses (value 1)"},
      {{"--at", "0.5", "--mass", "0"}, "--mass"},
      {{"--at", "0.5", "--mass", "1", "--masses", "1"}, "--masses"},
      {{"--at", "0.5", "--payloads", "-0.2"}, "--payloads (value 1)"},
      {{"--loads", dir + "/loads.json"}, "$.cafes[1].position_m"},
      {{"--at", "0.5", "--loads", dir + "/loads.json"}, "--at"},
      {{"--at", "0.5", "--mass", "40"}, "$.clamp"},  // the clamp cannot hold 40 kg at 2.1 m/s²... 84 N > 23.9 N
  };
  for (const Bad& c : cases) {
    std::vector<std::string> args{"sag", kLab};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"-o", out});
    const auto r = run_cafes(args);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(c.names) != std::string::npos);
    CHECK_FALSE(file_exists(out));
  }
}

namespace {
/// Taut-string largest sag of n evenly spaced loads P on span S with tension H (hand formula).
double even_closed_form(double S, int n, double P, double H) {
  double best = 0;
  for (int k = 1; k <= n; ++k) {
    const double xk = S * k / (n + 1);
    double m = 0;
    for (int i = 1; i <= n; ++i) {
      const double xi = S * i / (n + 1);
      m += P * std::min(xi, xk) * (S - std::max(xi, xk)) / S;
    }
    best = std::max(best, m / H);
  }
  return best;
}
}  // namespace

TEST_CASE("cafes scale reproduces the paper's study on the lab rig", "[cli][scale]") {
  const std::string dir = cafes::test::temp_dir(), out = dir + "/scale.json", svg = dir + "/scale.svg";
  const auto r = run_cafes({"scale", kLab, "-o", out, "--svg", svg});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(cafes::test::read_file(out));
  CHECK(j["format"] == "cafes.scale/2");
  CHECK(j["spans_m"] == json({2, 5, 10, 20, 50}));
  CHECK(j["cafe_counts"] == json({1, 2, 4, 8}));
  CHECK(j["pretensions_per_cable_N"].size() == 30);
  REQUIRE(j["curves"].size() == 20);
  const double P = 1.4 * 9.81;
  for (const json& c : j["curves"]) {
    const double S = c["span_m"], n = c["cafes"];
    INFO("span " << S << " m, " << n << " CAFEs");
    // The needed pretension per cable from the closed form: M_max/(6·0.013).
    const double hand = even_closed_form(S, static_cast<int>(n), P, 1.0) / (6 * 0.013);
    REQUIRE(c["required_pretension_per_cable_N"].is_number());
    CHECK(c["required_pretension_per_cable_N"].get<double>() == Approx(hand).epsilon(0.02));
    CHECK(c["exceeds_breaking_load"] == (hand > 7000));
    // Sag falls with pretension, and matches the closed form where the string is taut.
    const auto sags = c["max_sag_m"].get<std::vector<double>>();
    for (std::size_t i = 1; i < sags.size(); ++i) CHECK(sags[i] < sags[i - 1]);
    CHECK(sags.back() == Approx(even_closed_form(S, static_cast<int>(n), P, 6 * 3000.0)).epsilon(0.02));
  }
  // The paper's headline: 10 m, two CAFEs, 60 kgf per cable → 13 mm (pretension 588.6 N).
  for (const json& c : j["curves"]) {
    if (c["span_m"] == 10 && c["cafes"] == 2) {
      CHECK(c["required_pretension_per_cable_N"].get<double>() == Approx(588.6).epsilon(0.01));
    }
  }
  const std::string text = cafes::test::read_file(svg);
  CHECK(text.rfind("<svg", 0) == 0);
  CHECK(text.find("pretension per cable (N)") != std::string::npos);
  CHECK(text.find("largest sag (mm)") != std::string::npos);
  CHECK(text.find("span 50 m") != std::string::npos);
  CHECK(text.find("limit 13 mm") != std::string::npos);
  CHECK(r.err.find("span (m)") != std::string::npos);
}

TEST_CASE("cafes scale: options and bad options", "[cli][scale]") {
  const std::string dir = cafes::test::temp_dir(), out = dir + "/o.json", svg = dir + "/o.svg";
  auto r = run_cafes({"scale", source_path("data/rigs/greenhouse-12m.json"), "--spans", "4:12:4", "--cafes", "3",
                      "--pretensions", "500,1000,2000", "--max-sag", "0.02"});
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(r.out);
  CHECK(j["spans_m"] == json({4, 8, 12}));
  CHECK(j["curves"].size() == 3);
  CHECK(j["sag_model"] == "elastic");
  for (const char* bad : {"--spans", "--cafes", "--pretensions", "--max-sag"}) {
    const std::string value = std::string(bad) == "--cafes" ? "2.5" : "-1";
    r = run_cafes({"scale", kLab, bad, value, "-o", out, "--svg", svg});
    INFO(bad << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(bad) != std::string::npos);
    CHECK_FALSE(file_exists(out));
    CHECK_FALSE(file_exists(svg));
  }
  r = run_cafes({"scale", kLab, "--spans", "2:1:1"});
  CHECK(r.exit_code == 2);
}
