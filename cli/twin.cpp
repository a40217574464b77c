// `cafes twin SCENARIO --listen HOST:PORT [--mqtt HOST:PORT] [--time-scale K | --lockstep] [faults...] [--log FILE]`:
// a simulated rig (control/twin.hpp) serving one executive over TCP or MQTT.
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cafes/control/transport.hpp"
#include "cafes/control/twin.hpp"
#include "cafes/core/cancel.hpp"
#include "cafes/core/error.hpp"
#include "cafes/core/format.hpp"
#include "cafes/core/output.hpp"

namespace cafes::cli {

namespace {

struct TwinCliOptions {
  std::string scenario_path;
  std::string listen = "127.0.0.1:0";
  std::string mqtt;
  control::TwinClock clock;
  double max_duration_s = 86400;
  std::vector<std::string> slips, losses;
  std::string log_path, transcript_path;
  control::TwinOptions twin;
};

void check(bool ok, const std::string& option, const std::string& reason) {
  if (!ok) throw InputError(option, reason);
}

/// "ID<sep>NUMBER".
std::pair<std::string, double> id_value(const std::string& text, char sep, const std::string& option) {
  const auto at = text.rfind(sep);
  check(at != std::string::npos && at > 0 && at + 1 < text.size(), option,
        "must be CAFE" + std::string(1, sep) + "NUMBER, got \"" + text + "\"");
  double v = 0;
  try {
    std::size_t used = 0;
    v = std::stod(text.substr(at + 1), &used);
    check(used == text.size() - at - 1, option, "not a number in \"" + text + "\"");
  } catch (const std::logic_error&) {
    throw InputError(option, "not a number in \"" + text + "\"");
  }
  check(std::isfinite(v), option, "not a finite number in \"" + text + "\"");
  return {text.substr(0, at), v};
}

int run_twin_cli(TwinCliOptions o) {
  control::TwinFaults& f = o.twin.faults;
  check(o.clock.time_scale > 0 && o.clock.time_scale <= 1000, "--time-scale", "must be in (0, 1000]");
  check(f.speed_error > -0.5 && f.speed_error < 0.5, "--speed-error", "must be a fraction in (-0.5, 0.5)");
  check(f.knot_every_m >= 0 && std::isfinite(f.knot_every_m), "--knot-every", "must be >= 0 m");
  check(f.knot_every_m == 0 || f.knot_every_m >= 0.01, "--knot-every", "must be 0 (off) or >= 0.01 m");
  check(std::abs(f.knot_jump_m) <= 0.1, "--knot-jump", "must be in [-0.1, 0.1] m");
  check(f.engage_jitter_s >= 0 && f.engage_jitter_s <= 1, "--engage-jitter", "must be in [0, 1] s");
  check(!f.engage_delay_s || (*f.engage_delay_s >= 0 && *f.engage_delay_s <= 5), "--engage-delay", "must be in [0, 5] s");
  check(!f.switch_time_s || (*f.switch_time_s >= 0 && *f.switch_time_s <= 5), "--switch-time", "must be in [0, 5] s");
  check(f.noise_m >= 0 && f.noise_m <= 0.1, "--noise", "must be in [0, 0.1] m");
  check(!f.pretension_N || (*f.pretension_N > 0 && std::isfinite(*f.pretension_N)), "--pretension", "must be > 0 N");
  check(!f.damping_N_s_per_m || (*f.damping_N_s_per_m >= 0 && std::isfinite(*f.damping_N_s_per_m)), "--damping",
        "must be >= 0 N·s/m");
  check(o.twin.telemetry_rate_hz >= 1 && o.twin.telemetry_rate_hz <= 1000, "--rate", "must be in [1, 1000] Hz");
  check(o.max_duration_s > 0 && o.max_duration_s <= 1e6, "--max-duration", "must be in (0, 1e6] s");
  for (const std::string& s : o.slips) {
    const auto [id, v] = id_value(s, '=', "--slip");
    check(v > -0.5 && v < 0.5, "--slip", "the slip must be a fraction in (-0.5, 0.5)");
    f.slips.emplace_back(id, v);
  }
  for (const std::string& s : o.losses) {
    const auto [id, v] = id_value(s, '@', "--lose");
    check(v >= 0, "--lose", "the time must be >= 0 s");
    f.losses.emplace_back(id, v);
  }
  const Scenario sc = load_scenario_file(o.scenario_path);
  control::Twin twin(sc, o.twin);
  std::unique_ptr<control::Transport> tr;
  if (!o.mqtt.empty()) {
    tr = control::mqtt_connect(control::parse_host_port(o.mqtt, "--mqtt"), sc.rig.name, control::MqttRole::rig, 10);
    std::cerr << "twin " << sc.name << ": on MQTT " << o.mqtt << " as rig \"" << sc.rig.name << "\"" << std::endl;
  } else {
    const control::HostPort hp = control::parse_host_port(o.listen, "--listen");
    tr = control::tcp_accept(hp, [&](int port) {
      std::cerr << "twin " << sc.name << ": listening on " << hp.host << ":" << port << std::endl;
    }, 120);
  }
  std::string log, transcript;
  if (!o.transcript_path.empty()) {
    tr = control::recording(std::move(tr), [&](const control::Message& m) {
      transcript += control::to_json(m).dump();
      transcript += '\n';
    });
  }
  const control::TwinRun run = control::run_twin(
      twin, *tr, o.clock, o.max_duration_s,
      [&](const control::Telemetry& t) {
        if (o.log_path.empty()) return;
        nlohmann::json j{{"t_s", t.t_s}, {"cafe", t.cafe}, {"x_m", t.x_m}, {"z_m", t.z_m}, {"clamp", control::to_string(t.clamp)}};
        log += j.dump();
        log += '\n';
      },
      60, [] { return interrupted(); });
  tr.reset();
  // also after a signal: what the twin served up to it
  if (!o.log_path.empty()) write_output(o.log_path, log, OnSignal::finish);
  if (!o.transcript_path.empty()) write_output(o.transcript_path, transcript, OnSignal::finish);
  std::cerr << "twin " << sc.name << ": " << fmt("%.2f", run.duration_s) << " s of schedule in " << fmt("%.2f", run.wall_s)
            << " s (" << fmt("%.1f", run.wall_s > 0 ? run.duration_s / run.wall_s : 0.0) << "x), " << run.commands
            << " commands, " << run.telemetry_sent << " telemetry messages, " << run.faults << " faults" << std::endl;
  if (run.stopped) {
    std::cerr << "interrupted: the twin stopped serving (its logs are written)\n";
    return 130;
  }
  return 0;
}

}  // namespace

void setup_twin(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<TwinCliOptions>();
  auto* sub = app.add_subcommand("twin", "a simulated rig that obeys clamp commands and reports telemetry");
  sub->add_option("SCENARIO", o->scenario_path, "scenario JSON (its rig and CAFEs)")->required();
  sub->add_option("--listen", o->listen, "TCP address to serve, HOST:PORT (port 0: a free port, printed on stderr)");
  sub->add_option("--mqtt", o->mqtt, "MQTT broker HOST:PORT (instead of TCP)");
  auto* scale = sub->add_option("--time-scale", o->clock.time_scale, "schedule seconds per wall second (default 1)");
  sub->add_flag("--lockstep", o->clock.lockstep,
                "advance each telemetry instant only after the executive's ack (deterministic runs)")
      ->excludes(scale);
  sub->add_option("--seed", o->twin.faults.seed, "seed of the random faults (default 1)");
  sub->add_option("--speed-error", o->twin.faults.speed_error, "strand speed error, fraction (0.03 = +3 %)");
  sub->add_option("--knot-every", o->twin.faults.knot_every_m, "a knot passes the rollers every M m of drive cable");
  sub->add_option("--knot-jump", o->twin.faults.knot_jump_m, "position jump of a moving CAFE at each knot, m");
  sub->add_option("--engage-jitter", o->twin.faults.engage_jitter_s, "uniform error of each clamp effect in [-S, S], s");
  sub->add_option("--engage-delay", o->twin.faults.engage_delay_s, "true engage delay, s (default: the rig's)");
  sub->add_option("--switch-time", o->twin.faults.switch_time_s, "true cam switch time, s (default: the rig's)");
  sub->add_option("--slip", o->slips, "CAFE=F: that CAFE moves at the strand speed times (1 - F); repeatable");
  sub->add_option("--lose", o->losses, "CAFE@T: that CAFE stops answering at schedule time T; repeatable");
  sub->add_option("--noise", o->twin.faults.noise_m, "telemetry noise (std. dev. of x and z), m");
  sub->add_option("--pretension", o->twin.faults.pretension_N, "true pretension per cable, N (default: the rig's)");
  sub->add_option("--damping", o->twin.faults.damping_N_s_per_m, "true vertical damping, N·s/m (default: the rig's)");
  sub->add_option("--rate", o->twin.telemetry_rate_hz, "telemetry per CAFE per schedule second (default 50)");
  sub->add_flag("!--no-transients", o->twin.transients, "static sag only in z (no dynamics)");
  sub->add_option("--max-duration", o->max_duration_s, "stop after this much schedule time, s (default 86400)");
  sub->add_option("--log", o->log_path, "JSON lines of the true state of every CAFE at every telemetry instant");
  sub->add_option("--transcript", o->transcript_path, "JSON lines of every message sent and received, in order");
  sub->callback([o, &ctx] { ctx.exit_code = run_twin_cli(*o); });
}

}  // namespace cafes::cli
