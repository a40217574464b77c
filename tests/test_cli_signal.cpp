// Signals: SIGINT / SIGTERM during `cafes plan` stop the search and write the best
// schedule found so far (verified, "stopped": "signal", exit 0); a second signal ends the
// process at once; `design`, `plan-house`, `simulate` and a `twin` waiting for its executive stop with exit
// 130 and write nothing (`execute` and a running twin: tests/test_control.cpp, docs/cli.md).
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "cafes/planner/motion/scenario.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "cafes/planner/motion/verify.hpp"
#include "tests/support/cli_util.hpp"
#include "tests/support/large_scenario.hpp"

using namespace cafes;

namespace {

/// The 60-CAFE, 8,000-task scenario (20 × 1,500 in the sanitizer build, 20-40x slower),
/// written once per test run.
const std::string& large_scenario_file() {
  static const std::string path = [] {
    const std::string p = test::temp_dir() + "/large.json";
#ifdef CAFES_SANITIZED
    test::write_file(p, test::large_scenario_json(20, 1500).dump());
#else
    test::write_file(p, test::large_scenario_json(60, 8000).dump());
#endif
    return p;
  }();
  return path;
}

}  // namespace

TEST_CASE("a signal during cafes plan writes the best schedule so far, verified", "[plan][cli][signal]") {
  const int sig = GENERATE(SIGINT, SIGTERM);
  INFO("signal " << sig);
  const std::string out = test::temp_dir() + "/schedule.json";
  double after_s = 0;
  const auto r = test::run_cafes_signalled({"plan", large_scenario_file(), "-o", out, "--time-limit", "120"}, {sig},
                                           2.0, &after_s);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  // it was the signal that ended the search, not the limit (the latency is measured by bench_signal)
  CHECK(after_s < 60);
  CHECK(r.err.find("stopped by a signal") != std::string::npos);
  const auto j = nlohmann::json::parse(test::read_file(out));
  CHECK(j["stopped"] == "signal");
  CHECK(j["status"] == "feasible");
  const Scenario sc = load_scenario_file(large_scenario_file());
  const Schedule s = load_schedule_file(out);
  CHECK(s.cafes.size() == sc.cafes.size());
  CHECK(verify_schedule(sc, s).empty());
}

TEST_CASE("a signal during cafes plan -o FIFO writes the best schedule to its reader", "[plan][cli][signal]") {
  // the signal must not stop the writing: plan waits for the FIFO's reader and writes through
  const std::string dir = test::temp_dir(), fifo = dir + "/pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::string received;
  std::thread reader([&] {
    std::ifstream in(fifo);
    received.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  });
  const auto r =
      test::run_cafes_signalled({"plan", large_scenario_file(), "-o", fifo, "--time-limit", "120"}, {SIGINT}, 2.0);
  // a plan that ended without opening the FIFO leaves the reader waiting for a writer: be it
  const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
  if (fd >= 0) ::close(fd);
  reader.join();
  INFO(r.err);
  CHECK(r.exit_code == 0);
  REQUIRE(!received.empty());
  test::write_file(dir + "/received.json", received);
  const Schedule s = load_schedule_file(dir + "/received.json");
  CHECK(s.stopped == "signal");
  CHECK(verify_schedule(load_scenario_file(large_scenario_file()), s).empty());
}

TEST_CASE("a second signal ends cafes plan at once, writing nothing", "[plan][cli][signal]") {
  const std::string out = test::temp_dir() + "/schedule.json";
  const auto r = test::run_cafes_signalled({"plan", large_scenario_file(), "-o", out, "--time-limit", "120"},
                                           {SIGINT, SIGINT}, 1.0);
  CHECK(r.exit_code == 128 + SIGINT);
  CHECK(!test::file_exists(out));
}

TEST_CASE("a signal stops cafes design, plan-house, twin and simulate: exit 130, nothing written", "[cli][signal]") {
  const std::string dir = test::temp_dir();
  SECTION("design") {
    // early and late (the design takes about 3 s on a 2-core machine, most of it planning the
    // lines' days, which a signal must stop too)
    const double delay_s = GENERATE(0.3, 1.0);
    const auto r = test::run_cafes_signalled(
        {"design", test::source_path("data/greenhouses/venlo-50x12.json"), "-o", dir + "/d.json", "--svg", dir + "/d.svg"},
        {SIGINT}, delay_s);
    INFO("signal after " << delay_s << " s: " << r.err);
    CHECK(r.exit_code == 130);
    CHECK(r.err.find("interrupted") != std::string::npos);
    CHECK(!test::file_exists(dir + "/d.json"));
    CHECK(!test::file_exists(dir + "/d.svg"));
  }
  SECTION("plan-house") {
    const auto r = test::run_cafes_signalled({"plan-house", test::source_path("data/houses/venlo-50x12-day.json"), "-o",
                                              dir + "/h.json", "--svg", dir + "/h.svg"},
                                             {SIGTERM}, 0.5);
    INFO(r.err);
    CHECK(r.exit_code == 130);
    CHECK(r.err.find("interrupted") != std::string::npos);
    CHECK(!test::file_exists(dir + "/h.json"));
    CHECK(!test::file_exists(dir + "/h.svg"));
  }
  SECTION("twin, waiting for its executive") {
    const auto r =
        test::run_cafes_signalled({"twin", test::source_path("data/scenarios/paper-go-and-stop.json"), "--listen",
                                   "127.0.0.1:0", "--log", dir + "/twin.jsonl"},
                                  {SIGINT}, 0.3);
    INFO(r.err);
    CHECK(r.exit_code == 130);
    CHECK(r.err.find("interrupted") != std::string::npos);
    CHECK(!test::file_exists(dir + "/twin.jsonl"));
  }
  SECTION("simulate") {
    const std::string scen = test::source_path("data/scenarios/greenhouse-40m.json");
    REQUIRE(test::run_cafes({"plan", scen, "-o", dir + "/s.json", "--effort", "0.01", "--quiet"}).exit_code == 0);
    // lumped cable nodes: minutes of work, so the signal always comes in the middle of it
    const auto r = test::run_cafes_signalled({"simulate", scen, dir + "/s.json", "-o", dir + "/sim.json", "--csv",
                                              dir + "/sim.csv", "--cable-nodes", "4"},
                                             {SIGTERM}, 1.0);
    INFO(r.err);
    CHECK(r.exit_code == 130);
    CHECK(r.err.find("interrupted") != std::string::npos);
    CHECK(!test::file_exists(dir + "/sim.json"));
    CHECK(!test::file_exists(dir + "/sim.csv"));
  }
}
