// `cafes execute SCENARIO SCHEDULE --connect HOST:PORT [--mqtt HOST:PORT] [--open-loop] --log FILE`:
// plays a schedule on a rig (control/executive.hpp), closed loop unless --open-loop.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cafes/control/executive.hpp"
#include "cafes/control/transport.hpp"
#include "cafes/core/cancel.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"
#include "cafes/core/output.hpp"

namespace cafes::cli {

namespace {

struct ExecuteCliOptions {
  std::string scenario_path, schedule_path;
  std::string connect, mqtt, log_path;
  control::ExecutiveOptions exec;
};

void check(bool ok, const std::string& option, const std::string& reason) {
  if (!ok) throw InputError(option, reason);
}

int run_execute_cli(const ExecuteCliOptions& o) {
  control::ExecutiveOptions e = o.exec;
  e.terminate = [] { return interrupted(); };
  check(e.lead_s >= 0.05 && e.lead_s <= 60, "--lead", "must be in [0.05, 60] s");
  check(e.lost_after_s > 0 && e.lost_after_s <= 60, "--lost-after", "must be in (0, 60] s");
  check(e.hold_limit_s > 0 && e.hold_limit_s <= 3600, "--hold-limit", "must be in (0, 3600] s");
  check(e.replan_time_limit_s > 0 && e.replan_time_limit_s <= 60, "--replan-time-limit", "must be in (0, 60] s");
  check(e.replan_effort > 0 && e.replan_effort <= 60, "--replan-effort", "must be in (0, 60]");
  check(!o.connect.empty() || !o.mqtt.empty(), "--connect", "give the rig's address (or --mqtt)");
  const Scenario sc = load_scenario_file(o.scenario_path);
  const Schedule sch = load_schedule_file(o.schedule_path);
  std::unique_ptr<control::Transport> tr;
  if (!o.mqtt.empty()) {
    tr = control::mqtt_connect(control::parse_host_port(o.mqtt, "--mqtt"), sc.rig.name, control::MqttRole::executive, 10);
  } else {
    tr = control::tcp_connect(control::parse_host_port(o.connect, "--connect"), 10);
  }
  std::string log;
  const control::ExecutiveReport r = control::run_executive(sc, sch, *tr, e, [&](const nlohmann::json& line) {
    log += line.dump();
    log += '\n';
  });
  tr.reset();
  if (!o.log_path.empty()) write_output(o.log_path, log, OnSignal::finish);  // also after a signal
  std::cerr << "execute " << sc.name << (e.open_loop ? " (open loop)" : " (closed loop)") << ": " << r.tasks_done << " of "
            << r.tasks << " tasks done in " << fmt("%.2f", r.duration_s) << " s; " << r.commands_sent << " commands ("
            << r.retimings << " re-timed), " << r.holds << " held, " << r.corrections << " corrections, " << r.replans
            << " re-plans";
  if (!e.open_loop) std::cerr << "; clamp lag " << fmt("%+.3f", r.clamp_lag_s) << " s beyond the engage delay";
  if (!r.lost.empty()) {
    std::cerr << "; lost:";
    for (const std::string& id : r.lost) std::cerr << " " << id;
  }
  std::cerr << "\n";
  if (r.stopped) {
    // the rig is left standing; what happened up to here is in the log
    std::cerr << "interrupted: " << r.reason << "\n";
    return 130;
  }
  if (!r.complete) std::cerr << "not complete: " << r.reason << "\n";
  return r.complete ? 0 : 1;
}

}  // namespace

void setup_execute(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<ExecuteCliOptions>();
  auto* sub = app.add_subcommand("execute", "play a schedule on a rig, closed loop on its telemetry");
  sub->add_option("SCENARIO", o->scenario_path, "scenario JSON (cafes.scenario/1)")->required();
  sub->add_option("SCHEDULE", o->schedule_path, "schedule JSON (cafes.schedule/2)")->required();
  sub->add_option("--connect", o->connect, "the rig's TCP address, HOST:PORT");
  sub->add_option("--mqtt", o->mqtt, "MQTT broker HOST:PORT (instead of TCP)");
  sub->add_flag("--open-loop", o->exec.open_loop, "only play the schedule (no re-timing, no re-plans)");
  sub->add_option("--log", o->log_path, "JSON lines: every command sent, every re-plan, task events, faults");
  sub->add_option("--lead", o->exec.lead_s, "send commands this long before their cam starts, schedule s (default 1)");
  sub->add_option("--lost-after", o->exec.lost_after_s, "no telemetry for this long: the CAFE is lost, s (default 0.5)");
  sub->add_option("--hold-limit", o->exec.hold_limit_s, "re-plan when the guard holds a command this long, s (default 5)");
  sub->add_option("--replan-time-limit", o->exec.replan_time_limit_s, "wall-clock budget of a re-plan on a real-time rig (plan, schedule, verification), s (default 0.2)");
  sub->add_option("--replan-effort", o->exec.replan_effort,
                  "work limit of a re-plan on a lock-step rig (plan --effort units, default 0.2)");
  sub->add_option("--seed", o->exec.seed, "planner seed of re-plans (default 1)");
  sub->callback([o, &ctx] { ctx.exit_code = run_execute_cli(*o); });
}

}  // namespace cafes::cli
