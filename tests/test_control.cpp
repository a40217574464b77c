// The control loop end to end: protocol, twin, executive (open vs closed loop), a lost
// CAFE, TCP and MQTT (a real mosquitto on 127.0.0.1, free port). The runs whose outcome is
// asserted use the twin's lock-step clock (the twin advances only after the executive has
// answered each tick), so they give the same verdict on an idle and on a loaded machine;
// one real-time run checks only what does not depend on the load.
#include <catch2/catch.hpp>

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <future>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "cafes/control/evaluation.hpp"
#include "cafes/control/protocol.hpp"
#include "cafes/control/replan.hpp"
#include "cafes/control/rig_clock.hpp"
#include "cafes/control/transport.hpp"
#include "cafes/control/twin.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/json_view.hpp"
#include "cafes/core/splitmix64.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "tests/support/cli_util.hpp"

using namespace cafes;
using namespace cafes::control;
using namespace cafes::test;

namespace {

/// A free TCP port on 127.0.0.1 (bound and released; the broker binds it right after).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == 0);
  socklen_t len = sizeof sa;
  getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
  const int port = ntohs(sa.sin_port);
  ::close(fd);
  return port;
}

struct RunResult {
  CliResult execute;
  std::vector<nlohmann::json> twin_log, exec_log;
  RunEvaluation eval;
};

/// Lock-step (the default) or real time at 10x.
TwinClock lockstep() { return TwinClock{true, 1, 300}; }
TwinClock real_time(double scale) { return TwinClock{false, scale, 300}; }

/// The twin in a thread of this process (TCP port 0, or MQTT), `cafes execute` as a process
/// (sent SIGINT `signal_after_s` after it has started, when that is > 0); `twin_stop` ends the
/// twin's run when it returns true.
RunResult run_loop(const std::string& scenario_path, const std::string& schedule_path, const TwinOptions& twin_options,
                   bool open_loop, int mqtt_port = 0, const TwinClock& clock = lockstep(), double signal_after_s = 0,
                   const std::function<bool()>& twin_stop = {}) {
  const Scenario sc = load_scenario_file(scenario_path);
  const std::string dir = temp_dir();
  const std::string exec_log = dir + "/exec.jsonl";
  RunResult out;
  std::promise<int> port_promise;
  std::vector<Telemetry> truth;
  std::thread twin_thread([&] {
    Twin twin(sc, twin_options);
    std::unique_ptr<Transport> tr;
    if (mqtt_port > 0) {
      tr = mqtt_connect({"127.0.0.1", mqtt_port}, sc.rig.name, MqttRole::rig, 10);
      port_promise.set_value(mqtt_port);
    } else {
      tr = tcp_accept({"127.0.0.1", 0}, [&](int port) { port_promise.set_value(port); }, 60);
    }
    run_twin(twin, *tr, clock, 3600, [&](const Telemetry& t) { truth.push_back(t); }, 60, twin_stop);
  });
  const int port = port_promise.get_future().get();
  std::vector<std::string> args{"execute", scenario_path, schedule_path, "--log", exec_log};
  if (mqtt_port > 0) {
    args.insert(args.end(), {"--mqtt", "127.0.0.1:" + std::to_string(port)});
  } else {
    args.insert(args.end(), {"--connect", "127.0.0.1:" + std::to_string(port)});
  }
  if (open_loop) args.push_back("--open-loop");
  out.execute = signal_after_s > 0 ? run_cafes_signalled(args, {SIGINT}, signal_after_s) : run_cafes(args);
  twin_thread.join();
  for (const Telemetry& t : truth) {
    out.twin_log.push_back({{"t_s", t.t_s}, {"cafe", t.cafe}, {"x_m", t.x_m}, {"z_m", t.z_m}, {"clamp", to_string(t.clamp)}});
  }
  out.exec_log = read_json_lines(exec_log);
  out.eval = evaluate_run(sc, out.twin_log, out.exec_log);
  return out;
}

/// A schedule of the scenario, the same on any machine (a work limit, not a time limit).
std::string planned(const std::string& scenario) {
  const std::string path = temp_dir() + "/schedule.json";
  const CliResult r = run_cafes({"plan", scenario, "-o", path, "--quiet", "--effort", "0.5", "--time-limit", "120"});
  REQUIRE(r.exit_code == 0);
  return path;
}

/// The executive's log without what a run may measure on the wall clock (re-plan times).
std::vector<nlohmann::json> without_wall_times(std::vector<nlohmann::json> log) {
  for (nlohmann::json& line : log) line.erase("plan_time_s");
  return log;
}

TwinOptions faulty() {
  TwinOptions o;
  o.faults.speed_error = 0.03;
  o.faults.knot_every_m = 0.25;
  o.faults.knot_jump_m = 0.002;
  return o;
}

}  // namespace

TEST_CASE("control messages round-trip and are read strictly", "[control]") {
  const std::vector<Message> messages{
      Hello{"lab", {"A", "B"}, false, 20, 50}, Hello{"lab", {"A"}, true, 1, 50}, Start{}, End{}, Tick{0.02, 3}, Ack{0.02, 0}, ClampMessage{"c1", "A", ClampState::upper, 1.25},
      StopMessage{"*"}, Telemetry{2.5, "A", 0.4, -0.0025, ClampReport::switching}, TaskEvent{3, "A", "t1", false},
      Fault{4, "B", "late-command", "late"}};
  for (const Message& m : messages) {
    const nlohmann::json j = to_json(m);
    CHECK(to_json(message_from_json(j, "test")) == j);
  }
  nlohmann::json bad = to_json(Telemetry{1, "A", 0.4, 0, ClampReport::upper});
  bad["speed"] = 1;
  CHECK_THROWS_WITH(message_from_json(bad, "test"), Catch::Contains("test: $.speed: unknown key"));
  bad = to_json(Telemetry{1, "A", 0.4, 0, ClampReport::upper});
  bad["x_mm"] = 400;  // a misspelt key is named with the one that was meant
  CHECK_THROWS_WITH(message_from_json(bad, "test"), Catch::Contains("test: $.x_mm: unknown key; did you mean \"x_m\"?"));
  bad = to_json(Hello{"lab", {"A"}, true, 1, 50});
  bad["cafes"] = {{{"id", "A"}}};  // not a string: named by its path
  CHECK_THROWS_WITH(message_from_json(bad, "test"), Catch::Contains("$.cafes[0]"));
  bad = to_json(Start{});
  bad["at"] = 0;  // a message without fields has none
  CHECK_THROWS_WITH(message_from_json(bad, "test"), Catch::Contains("$.at: unknown key"));
  bad = to_json(Fault{4, "B", "late-command", "late"});
  bad["x-note"] = "annotated";  // an annotation, as in every format
  CHECK(std::get<Fault>(message_from_json(bad, "test")).code == "late-command");
  bad = to_json(ClampMessage{"c", "A", ClampState::upper, 1});
  bad["clamp"] = "sideways";
  CHECK_THROWS_AS(message_from_json(bad, "test"), InputError);
  bad = to_json(Hello{"lab", {"A"}, true, 1, 50});
  bad["time_scale"] = 10;
  CHECK_THROWS_WITH(message_from_json(bad, "test"), Catch::Contains("no time scale"));
  bad = to_json(Hello{"lab", {"A"}, false, 10, 50});
  bad.erase("clock");  // a rig that does not say runs in real time
  CHECK(!std::get<Hello>(message_from_json(bad, "test")).lockstep);
  bad.erase("time_scale");
  CHECK_THROWS_WITH(message_from_json(bad, "test"), Catch::Contains("time_scale"));
  bad = to_json(Tick{1, 2});
  bad["messages"] = 1.5;
  CHECK_THROWS_WITH(message_from_json(bad, "test"), Catch::Contains("integer"));
}

TEST_CASE("the rig clock is bounded from below by the fastest delivery and never reads a late burst as the present", "[control]") {
  // a rig at 20x stamps a message every 0.02 rig s; the link delays each by 1 ms to 6 ms
  // (wall), and every 50th message opens a 40 ms stall whose messages all arrive at its end
  const double scale = GENERATE(1.0, 20.0);
  SplitMix64 g{7};
  RigClock clock(scale);
  double fastest = 1e9, stall_end = -1;
  for (int k = 0; k < 2000; ++k) {
    const double t_s = 0.02 * k;  // rig time
    const double sent_wall = t_s / scale;
    double arrive = sent_wall + g.uniform(0.001, 0.006);
    if (k % 50 == 25) stall_end = arrive + 0.04;
    if (arrive < stall_end) arrive = stall_end;
    clock.observe(t_s, arrive);
    fastest = std::min(fastest, arrive - sent_wall);
    const double truth = arrive * scale;  // the rig's clock when the message arrives
    const double now = clock.now(arrive);
    CHECK(now <= truth + 1e-9);  // never ahead of the rig
    // behind by at most the fastest delivery so far and the drift it forgets (1e-4 per rig s)
    CHECK(truth - now <= scale * fastest + 1e-4 * truth + 1e-9);
  }
  CHECK(clock.jitter_s() >= scale * 0.03);  // the stalls are seen
  clock.observe_late_command(0.1);
  CHECK(clock.command_lateness_s() == Approx(0.1));
}

TEST_CASE("a re-plan starts from the nearest positions that keep the gap rule", "[control][replan]") {
  Scenario sc = load_scenario_file(source_path("data/scenarios/mixed-mode-lab.json"));
  REQUIRE(sc.cafes.size() == 3);
  for (CafeSpec& c : sc.cafes) c.has_zone = false;  // the travel range only
  const double g01 = sc.required_distance_m(0, 1), g12 = sc.required_distance_m(1, 2);
  const std::vector<bool> none(3, false);
  SECTION("positions that keep it are kept exactly") {
    sc.cafes[0].position_m = 0.3, sc.cafes[1].position_m = 0.3 + g01, sc.cafes[2].position_m = 1.2;
    CHECK(feasible_start(sc, none) == std::vector<double>{0.3, 0.3 + g01, 1.2});
  }
  SECTION("two CAFEs 1 mm too close each give half of it; beside a fixed one the other gives all") {
    sc.cafes[0].position_m = 0.5, sc.cafes[1].position_m = 0.5 + g01 - 0.001, sc.cafes[2].position_m = 1.3;
    std::vector<double> x = feasible_start(sc, none);
    CHECK(x[0] == Approx(0.4995).margin(1e-12));
    CHECK(x[1] == Approx(0.5 + g01 - 0.0005).margin(1e-12));
    CHECK(x[2] == 1.3);
    x = feasible_start(sc, {false, true, false});
    CHECK(x[0] == Approx(0.499).margin(1e-12));
    CHECK(x[1] == 0.5 + g01 - 0.001);
  }
  SECTION("random states within noise of the limit: the result keeps the rule, no farther than pushing apart") {
    SplitMix64 rng{11};
    for (int k = 0; k < 200; ++k) {
      const double x0 = rng.uniform(0.3, 0.5);
      sc.cafes[0].position_m = x0;
      sc.cafes[1].position_m = x0 + g01 + rng.uniform(-0.004, 0.002);
      sc.cafes[2].position_m = sc.cafes[1].position_m + g12 + rng.uniform(-0.004, 0.002);
      const std::vector<bool> fixed{false, rng.uniform(0, 1) < 0.3, false};
      const std::vector<double> x = feasible_start(sc, fixed);
      CHECK(x[1] - x[0] >= g01 - 1e-9);  // the planner's tolerance
      CHECK(x[2] - x[1] >= g12 - 1e-9);
      if (fixed[1]) CHECK(x[1] == sc.cafes[1].position_m);
      // a feasible alternative: push each CAFE away from the fixed one (or rightwards) just enough
      std::vector<double> push{sc.cafes[0].position_m, sc.cafes[1].position_m, sc.cafes[2].position_m};
      if (fixed[1]) {
        push[0] = std::min(push[0], push[1] - g01);
      } else {
        push[1] = std::max(push[1], push[0] + g01);
      }
      push[2] = std::max(push[2], push[1] + g12);
      double d_opt = 0, d_push = 0;
      for (int i = 0; i < 3; ++i) {
        d_opt += std::pow(x[i] - sc.cafes[i].position_m, 2);
        d_push += std::pow(push[i] - sc.cafes[i].position_m, 2);
      }
      CHECK(d_opt <= d_push + 1e-15);
    }
  }
}

TEST_CASE("a task is reachable when CAFEs that still answer can take all its places", "[control][replan]") {
  // mixed-mode-lab: A, B, C (0.12 m bodies, 20 mm gap); C lost at 1.15 m
  // (zones dropped: a re-plan widens a lost CAFE's neighbours' zones up to its body)
  Scenario sc = load_scenario_file(source_path("data/scenarios/mixed-mode-lab.json"));
  for (CafeSpec& c : sc.cafes) c.has_zone = false;
  sc.cafes[2].position_m = 1.15;
  sc.cafes[2].has_zone = true;
  sc.cafes[2].zone_min_m = sc.cafes[2].zone_max_m = 1.15;
  const std::vector<bool> lost{false, false, true};
  const auto task = [&](const std::string& id) {
    TaskSpec t = sc.tasks[sc.task_index(id)];
    t.cafes.clear();  // any crew
    return t;
  };
  CHECK(reachable(sc, task("prune-1"), lost));    // 1.0 m: B reaches up to 1.15 − 0.14 = 1.01 m
  CHECK(!reachable(sc, task("prune-2"), lost));   // 1.3 m: beyond C
  CHECK(!reachable(sc, task("prune-3"), lost));   // 1.15 m: under C
  CHECK(reachable(sc, task("lift"), lost));       // A and B together
  CHECK(reachable(sc, task("spread"), lost));
  TaskSpec far = task("lift");
  far.position_m = 1.0;  // B at 1.15 m: under C
  CHECK(!reachable(sc, far, lost));
  sc.cafes[2].has_zone = false;  // C answers again
  CHECK(reachable(sc, task("prune-2"), {false, false, false}));
}

TEST_CASE("the twin moves at the true strand speed, jumps at knots and reports switching", "[control][twin]") {
  const Scenario sc = load_scenario_file(source_path("data/scenarios/paper-go-and-stop.json"));
  TwinOptions o;
  o.transients = false;
  o.faults.speed_error = 0.03;
  o.faults.knot_every_m = 0.5;
  o.faults.knot_jump_m = 0.004;
  Twin twin(sc, o);
  const double v = sc.rig.drive.speed_mps, delay = sc.rig.clamp.engage_delay_s;
  twin.command(ClampMessage{"on", "A", ClampState::upper, 1.0}, 0.0);
  twin.command(ClampMessage{"off", "A", ClampState::stationary, 5.0}, 0.0);
  twin.advance(1.0 - delay + 0.01);
  CHECK(twin.truth()[0].clamp == ClampReport::switching);
  twin.advance(8.0);
  const Telemetry t = twin.truth()[0];
  CHECK(t.clamp == ClampReport::stationary);
  // 4 s at 1.03 v, plus one knot (0.5 m of drive cable pass after 0.5 / (1.03 v) s)
  const int knots = static_cast<int>(std::floor(5.0 * 1.03 * v / 0.5));
  CHECK(t.x_m - sc.cafes[0].position_m == Approx(4.0 * 1.03 * v + knots * 0.004).margin(1e-9));
  CHECK(t.z_m < 0);  // it sags
}

TEST_CASE("open loop drifts by tens of mm, closed loop keeps every task within 3 mm (TCP)", "[control][tcp]") {
  const std::string scenario = source_path("data/scenarios/paper-go-and-stop.json");
  const std::string schedule = planned(scenario);
  const RunResult open = run_loop(scenario, schedule, faulty(), true);
  INFO(open.execute.err);
  CHECK(open.execute.exit_code == 0);
  CHECK(open.eval.worst_task_error_m > 0.02);
  const RunResult closed = run_loop(scenario, schedule, faulty(), false);
  INFO(closed.execute.err);
  CHECK(closed.execute.exit_code == 0);
  CHECK(closed.eval.tasks_done == closed.eval.tasks);
  CHECK(closed.eval.worst_task_error_m <= 0.003);
}

TEST_CASE("closed loop on the mixed-mode lab scenario: tasks within 3 mm, neighbours apart", "[control][tcp]") {
  const std::string scenario = source_path("data/scenarios/mixed-mode-lab.json");
  const std::string schedule = planned(scenario);
  const RunResult closed = run_loop(scenario, schedule, faulty(), false);
  INFO(closed.execute.err);
  CHECK(closed.execute.exit_code == 0);
  CHECK(closed.eval.tasks_done == 7);
  CHECK(closed.eval.worst_task_error_m <= 0.003);
  CHECK(closed.eval.worst_pair_error_m <= 0.003);
  const Scenario sc = load_scenario_file(scenario);
  CHECK(closed.eval.min_clearance_m >= sc.rig.min_gap_m - 1e-6);
}

/// Three CAFEs on the lab rig; C has three tasks, the last two of which it never gets to do:
/// it is lost at 4.5 s (after c1, before c2).
std::string three_on_lab() {
  const std::string scenario = temp_dir() + "/three.json";
  write_file(scenario, R"({"format": "cafes.scenario/1", "name": "three-on-lab", "rig": ")" +
                           source_path("data/rigs/epfl-1.5m.json") + R"(",
    "cafes": [{"id": "A", "position_m": 0.2, "length_m": 0.12}, {"id": "B", "position_m": 0.6, "length_m": 0.12},
              {"id": "C", "position_m": 1.2, "length_m": 0.12}],
    "tasks": [{"id": "a1", "position_m": 0.3, "duration_s": 2, "cafe": "A"},
              {"id": "b1", "position_m": 0.7, "duration_s": 2, "cafe": "B"},
              {"id": "c1", "position_m": 1.1, "duration_s": 2, "cafe": "C"},
              {"id": "c2", "position_m": 0.95, "duration_s": 3, "cafe": "C", "after": ["c1"]},
              {"id": "c3", "position_m": 0.85, "duration_s": 3, "cafe": "C", "after": ["c2"]}]})");
  return scenario;
}

TwinOptions c_lost() {
  TwinOptions o = faulty();
  o.faults.losses = {{"C", 4.5}};
  return o;
}

TEST_CASE("a CAFE lost mid-run has its remaining tasks done by the others", "[control][tcp]") {
  const std::string scenario = three_on_lab();
  const std::string schedule = planned(scenario);
  const TwinOptions o = c_lost();
  const RunResult r = run_loop(scenario, schedule, o, false);
  INFO(r.execute.err);
  CHECK(r.execute.exit_code == 0);
  CHECK(r.eval.tasks_done == 5);
  CHECK(r.eval.replans >= 1);
  for (const nlohmann::json& line : r.exec_log) {
    if (line["type"] == "task" && (line["task"] == "c2" || line["task"] == "c3")) CHECK(line["cafe"] != "C");
  }
  CHECK(r.eval.worst_task_error_m <= 0.003);
  // the re-plan stops at its work limit, not at a time limit: a second run is the same run
  const RunResult again = run_loop(scenario, schedule, o, false);
  CHECK(without_wall_times(again.exec_log) == without_wall_times(r.exec_log));
  CHECK(again.twin_log == r.twin_log);
}

TEST_CASE("a signal stops cafes execute: every CAFE on the stationary cable, the log written, exit 130",
          "[control][tcp][signal]") {
  const std::string scenario = source_path("data/scenarios/mixed-mode-lab.json");
  const Scenario sc = load_scenario_file(scenario);
  // real time at 4x: the signal comes about 4 s into the 28 s schedule, with CAFEs on the move
  const RunResult r = run_loop(scenario, planned(scenario), TwinOptions{}, false, 0, real_time(4), 1.0);
  INFO(r.execute.err);
  CHECK(r.execute.exit_code == 130);
  CHECK(r.execute.err.find("interrupted") != std::string::npos);
  CHECK(r.eval.tasks_done < r.eval.tasks);
  // a stop for every CAFE in the executive's log, and the twin's last report of each: standing
  std::map<std::string, int> stops;
  for (const nlohmann::json& line : r.exec_log) {
    if (line.value("type", "") == "stop") ++stops[line.at("cafe").get<std::string>()];
  }
  for (const CafeSpec& c : sc.cafes) {
    INFO("CAFE " << c.id);
    CHECK(stops[c.id] >= 1);
    const nlohmann::json* last = nullptr;
    const nlohmann::json* earlier = nullptr;  // 0.1 s of schedule time before it
    for (const nlohmann::json& t : r.twin_log) {
      if (t.at("cafe") != c.id) continue;
      last = &t;
    }
    REQUIRE(last);
    for (const nlohmann::json& t : r.twin_log) {
      if (t.at("cafe") == c.id && t.at("t_s").get<double>() <= last->at("t_s").get<double>() - 0.1) earlier = &t;
    }
    REQUIRE(earlier);
    CHECK(last->at("clamp") == "stationary");
    CHECK(last->at("x_m").get<double>() == Approx(earlier->at("x_m").get<double>()).margin(1e-9));
  }
}

TEST_CASE("a rig that goes away mid-run ends cafes execute with exit 1, naming it", "[control][tcp]") {
  const std::string scenario = source_path("data/scenarios/paper-go-and-stop.json");
  int ticks = 0;  // the twin stops serving after 200 telemetry instants (4 s of the 55 s schedule)
  const RunResult r = run_loop(scenario, planned(scenario), TwinOptions{}, false, 0, lockstep(), 0,
                               [&] { return ++ticks > 200; });
  INFO(r.execute.err);
  CHECK(r.execute.exit_code == 1);
  CHECK(r.execute.err.find("the rig's connection ended") != std::string::npos);
  CHECK(r.eval.tasks_done < r.eval.tasks);
}

TEST_CASE("the same runs through a real MQTT broker", "[control][mqtt]") {
  const int port = free_port();
  const std::string dir = temp_dir();
  write_file(dir + "/mosquitto.conf", "listener " + std::to_string(port) + " 127.0.0.1\nallow_anonymous true\npersistence false\nset_tcp_nodelay true\n");
  const pid_t broker = fork();
  if (broker == 0) {
    execl("/usr/sbin/mosquitto", "mosquitto", "-c", (dir + "/mosquitto.conf").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  REQUIRE(broker > 0);
  struct Stop {
    pid_t pid;
    ~Stop() {
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
    }
  } stop{broker};
  const std::string scenario = source_path("data/scenarios/mixed-mode-lab.json");
  const std::string schedule = planned(scenario);
  const RunResult closed = run_loop(scenario, schedule, faulty(), false, port);
  INFO(closed.execute.err);
  CHECK(closed.execute.exit_code == 0);
  CHECK(closed.eval.tasks_done == 7);
  INFO("worst task error " << closed.eval.worst_task_error_m << " m, worst pair error " << closed.eval.worst_pair_error_m
                            << " m, smallest clearance " << closed.eval.min_clearance_m << " m");
  CHECK(closed.eval.worst_task_error_m <= 0.003);
  CHECK(closed.eval.worst_pair_error_m <= 0.003);
  const Scenario sc = load_scenario_file(scenario);
  CHECK(closed.eval.min_clearance_m >= sc.rig.min_gap_m - 1e-6);
  // lock-step: the broker changes nothing, the run over TCP is the same run
  const RunResult tcp = run_loop(scenario, schedule, faulty(), false);
  CHECK(without_wall_times(tcp.exec_log) == without_wall_times(closed.exec_log));
  CHECK(tcp.twin_log == closed.twin_log);
  // and a CAFE lost mid-run: its remaining tasks done by the others, as over TCP
  const std::string three = three_on_lab(), three_schedule = planned(three);
  const RunResult lost = run_loop(three, three_schedule, c_lost(), false, port);
  INFO(lost.execute.err);
  CHECK(lost.execute.exit_code == 0);
  CHECK(lost.eval.tasks_done == 5);
  CHECK(lost.eval.replans == 1);
  CHECK(lost.eval.worst_task_error_m <= 0.003);
  const RunResult lost_tcp = run_loop(three, three_schedule, c_lost(), false);
  CHECK(without_wall_times(lost_tcp.exec_log) == without_wall_times(lost.exec_log));
}

TEST_CASE("a real-time run: the twin's clock runs on whatever the executive does", "[control][tcp][heavy]") {
  // Only what holds however loaded the machine is: every task is done (the executive waits
  // for each CAFE to stand still at its place, or starts it where it stopped), every
  // telemetry instant is on the twin's grid, no command asks for an effect before the
  // executive sent it. How close the tasks come depends on the load: the lock-step runs
  // above assert that.
  const std::string scenario = source_path("data/scenarios/paper-go-and-stop.json");
  const std::string schedule = planned(scenario);
  const RunResult r = run_loop(scenario, schedule, faulty(), false, 0, real_time(20));
  INFO(r.execute.err);
  CHECK(r.execute.exit_code == 0);
  CHECK(r.eval.tasks_done == r.eval.tasks);
  REQUIRE(!r.twin_log.empty());
  for (std::size_t k = 0; k < r.twin_log.size(); ++k) {
    CHECK(r.twin_log[k]["t_s"].get<double>() == Approx(static_cast<double>(k) / 50).margin(1e-9));
  }
  int commands = 0;
  for (const nlohmann::json& line : r.exec_log) {
    if (line["type"] != "clamp") continue;
    ++commands;
    CHECK(line["effect_s"].get<double>() >= line["sent_s"].get<double>());
  }
  CHECK(commands >= 2 * r.eval.tasks);
}

TEST_CASE("a CAFE late to leave a place is never run into: the guard assumes only committed motion", "[control][tcp]") {
  // A works at 0.6 m, then B works at 0.65 m, closer than the two bodies and the gap allow
  // while A is there: the plan brings B in as A leaves. A's clamp slips (it moves 25 %
  // slower), so it reaches its task late and leaves late; B must wait for it.
  const std::string dir = temp_dir();
  const std::string scenario = dir + "/late.json";
  write_file(scenario, R"({"format": "cafes.scenario/1", "name": "late-to-leave", "rig": ")" +
                           source_path("data/rigs/epfl-1.5m.json") + R"(",
    "cafes": [{"id": "A", "position_m": 0.2, "length_m": 0.12}, {"id": "B", "position_m": 1.2, "length_m": 0.12}],
    "tasks": [{"id": "a1", "position_m": 0.6, "duration_s": 2, "cafe": "A"},
              {"id": "a2", "position_m": 0.3, "duration_s": 1, "cafe": "A", "after": ["a1"]},
              {"id": "b1", "position_m": 0.65, "duration_s": 2, "cafe": "B", "after": ["a1"]}]})");
  const std::string schedule = planned(scenario);
  TwinOptions o = faulty();
  o.faults.slips = {{"A", 0.25}};
  const RunResult r = run_loop(scenario, schedule, o, false);
  INFO(r.execute.err);
  CHECK(r.execute.exit_code == 0);
  CHECK(r.eval.tasks_done == 3);
  CHECK(r.eval.worst_task_error_m <= 0.003);
  const Scenario sc = load_scenario_file(scenario);
  INFO("closest " << r.eval.min_clearance_at);
  CHECK(r.eval.min_clearance_m >= sc.rig.min_gap_m - 1e-6);
  for (const nlohmann::json& line : r.exec_log) CHECK(!(line["type"] == "fault" && line["code"] == "collision"));
}

TEST_CASE("a lost CAFE's tasks that no other CAFE can reach are abandoned, the others are done", "[control][tcp]") {
  // C is lost at 14 s during prune-3 (at 1.15 m, under its body); prune-2 (1.3 m) lies
  // beyond it, where no other CAFE can go: the re-plan gives both up and does the rest
  const std::string scenario = source_path("data/scenarios/mixed-mode-lab.json");
  const std::string schedule = planned(scenario);
  TwinOptions o = faulty();
  o.faults.losses = {{"C", 14.2}};
  const RunResult r = run_loop(scenario, schedule, o, false);
  INFO(r.execute.err);
  CHECK(r.execute.exit_code == 1);  // not every task is done
  CHECK_THAT(r.execute.err, Catch::Contains("2 task(s) abandoned"));
  CHECK(r.eval.tasks_done == 5);
  CHECK(r.eval.worst_task_error_m <= 0.003);
  int replans = 0;
  for (const nlohmann::json& line : r.exec_log) {
    if (line["type"] != "replan") continue;
    ++replans;
    CHECK(line["abandoned"] == 2);
    CHECK(line["violations"] == 0);
  }
  CHECK(replans == 1);
  for (const nlohmann::json& line : r.exec_log) {
    if (line["type"] == "task" && line["event"] == "end") CHECK(line["task"] != "prune-2");
  }
}

TEST_CASE("the closed loop learns how late the clamps really take effect from the first motion", "[control][tcp]") {
  // the rig says its clamps engage 0.15 s after the cam starts; the twin's take 0.5 s: open
  // loop every move starts and stops 0.35 s late, and closed loop without the lag every stop
  // would come 18 mm beyond its place at 51.5 mm/s. The executive measures the lag when the
  // first motion begins and sends every clamp-off that much ahead: no stop needs correcting.
  const std::string scenario = source_path("data/scenarios/paper-go-and-stop.json");
  const std::string schedule = planned(scenario);
  TwinOptions o = faulty();
  o.faults.engage_delay_s = 0.5;
  const RunResult closed = run_loop(scenario, schedule, o, false);
  INFO(closed.execute.err);
  CHECK(closed.execute.exit_code == 0);
  CHECK(closed.eval.tasks_done == closed.eval.tasks);
  CHECK(closed.eval.worst_task_error_m <= 0.003);
  CHECK_THAT(closed.execute.err, Catch::Contains(" 0 corrections"));
  // the lag it measured is the twin's: 0.5 s − 0.15 s
  const std::size_t at = closed.execute.err.find("clamp lag ");
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(closed.execute.err.substr(at + 10)) == Approx(0.35).margin(0.01));
}

TEST_CASE("a CAFE that stopped beyond its place by more than the shortest move is moved back before its task", "[control][tcp]") {
  // clamps 0.5 s later than the rig says; the first move is 20 mm: its clamp-off must go out
  // before the motion shows the lag, and the CAFE stops 17 mm beyond the place, more than
  // the shortest move it can make (a switch time's travel, 16.5 mm at 51.5 mm/s). It is moved
  // back (one correction) and the task runs at its place; the second move is timed with the lag.
  const std::string scenario = temp_dir() + "/short.json";
  write_file(scenario, R"({"format": "cafes.scenario/1", "name": "short-first-move", "rig": ")" +
                           source_path("data/rigs/epfl-1.5m-50mmps.json") + R"(",
    "cafes": [{"id": "A", "position_m": 0.15, "length_m": 0.12}],
    "tasks": [{"id": "a1", "position_m": 0.17, "duration_s": 1, "cafe": "A"},
              {"id": "a2", "position_m": 0.5, "duration_s": 1, "cafe": "A", "after": ["a1"]}]})");
  const std::string schedule = planned(scenario);
  TwinOptions o = faulty();
  o.faults.engage_delay_s = 0.65;
  const RunResult closed = run_loop(scenario, schedule, o, false);
  INFO(closed.execute.err);
  CHECK(closed.execute.exit_code == 0);
  CHECK(closed.eval.tasks_done == 2);
  CHECK(closed.eval.worst_task_error_m <= 0.003);
  CHECK_THAT(closed.execute.err, Catch::Contains(" 1 corrections"));
}
