#include "cafes/control/protocol.hpp"

#include <limits>

#include <nlohmann/json.hpp>

#include "cafes/core/error.hpp"
#include "cafes/core/json_view.hpp"

namespace cafes::control {

namespace {

using nlohmann::json;

template <class... F>
struct Overload : F... {
  using F::operator()...;
};
template <class... F>
Overload(F...) -> Overload<F...>;

ClampState clamp_state(const JsonView& v) {
  const auto c = clamp_state_from_string(v.string());
  if (!c) v.fail("must be \"lower\", \"stationary\" or \"upper\"");
  return *c;
}

}  // namespace

const char* to_string(ClampReport clamp) {
  switch (clamp) {
    case ClampReport::lower: return "lower";
    case ClampReport::stationary: return "stationary";
    case ClampReport::upper: return "upper";
    case ClampReport::switching: return "switching";
  }
  return "?";
}

std::optional<ClampReport> clamp_report_from_string(const std::string& name) {
  if (name == "lower") return ClampReport::lower;
  if (name == "stationary") return ClampReport::stationary;
  if (name == "upper") return ClampReport::upper;
  if (name == "switching") return ClampReport::switching;
  return std::nullopt;
}

const char* type_name(const Message& message) {
  return std::visit(Overload{[](const Hello&) { return "hello"; }, [](const Start&) { return "start"; },
                             [](const End&) { return "end"; }, [](const ClampMessage&) { return "clamp"; },
                             [](const StopMessage&) { return "stop"; }, [](const Telemetry&) { return "telemetry"; },
                             [](const TaskEvent&) { return "task"; }, [](const Fault&) { return "fault"; },
                             [](const Tick&) { return "tick"; }, [](const Ack&) { return "ack"; }},
                    message);
}

json to_json(const Message& message) {
  json j = std::visit(
      Overload{[](const Hello& m) {
                 json h{{"rig", m.rig}, {"cafes", m.cafes}, {"clock", m.lockstep ? "lockstep" : "real-time"},
                        {"telemetry_rate_hz", m.telemetry_rate_hz}};
                 if (!m.lockstep) h["time_scale"] = m.time_scale;
                 return h;
               },
               [](const Start&) { return json::object(); }, [](const End&) { return json::object(); },
               [](const ClampMessage& m) {
                 return json{{"id", m.id}, {"cafe", m.cafe}, {"clamp", cafes::to_string(m.clamp)}, {"effect_s", m.effect_s}};
               },
               [](const StopMessage& m) { return json{{"cafe", m.cafe}}; },
               [](const Telemetry& m) {
                 return json{{"t_s", m.t_s}, {"cafe", m.cafe}, {"x_m", m.x_m}, {"z_m", m.z_m}, {"clamp", to_string(m.clamp)}};
               },
               [](const TaskEvent& m) {
                 return json{{"t_s", m.t_s}, {"cafe", m.cafe}, {"task", m.task}, {"event", m.start ? "start" : "end"}};
               },
               [](const Fault& m) { return json{{"t_s", m.t_s}, {"cafe", m.cafe}, {"code", m.code}, {"message", m.message}}; },
               [](const Tick& m) { return json{{"t_s", m.t_s}, {"messages", m.messages}}; },
               [](const Ack& m) { return json{{"t_s", m.t_s}, {"messages", m.messages}}; }},
      message);
  j["type"] = type_name(message);
  return j;
}

namespace {

/// The message `v` holds, every key of its type read (the caller refuses the others).
Message read_message(const JsonView& v) {
  const std::string type = v.at("type").string();
  if (type == "hello") {
    Hello m;
    m.rig = v.at("rig").string();
    for (const JsonView& c : v.at("cafes").items()) m.cafes.push_back(c.nonempty_string());
    if (const auto clock = v.find("clock")) {
      const std::string name = clock->string();
      if (name != "real-time" && name != "lockstep") clock->fail("must be \"real-time\" or \"lockstep\"");
      m.lockstep = name == "lockstep";
    }
    if (m.lockstep) {
      if (const auto scale = v.find("time_scale")) scale->fail("a lock-step rig has no time scale");
    } else {
      m.time_scale = v.positive("time_scale");
    }
    m.telemetry_rate_hz = v.positive("telemetry_rate_hz");
    return m;
  }
  if (type == "start") return Start{};
  if (type == "end") return End{};
  if (type == "clamp") {
    ClampMessage m;
    m.id = v.at("id").nonempty_string();
    m.cafe = v.at("cafe").nonempty_string();
    m.clamp = clamp_state(v.at("clamp"));
    m.effect_s = v.non_negative("effect_s");
    return m;
  }
  if (type == "stop") return StopMessage{v.at("cafe").nonempty_string()};
  if (type == "telemetry") {
    Telemetry m;
    m.t_s = v.non_negative("t_s");
    m.cafe = v.at("cafe").nonempty_string();
    m.x_m = v.number("x_m");
    m.z_m = v.number("z_m");
    const auto c = clamp_report_from_string(v.at("clamp").string());
    if (!c) v.at("clamp").fail("must be \"lower\", \"stationary\", \"upper\" or \"switching\"");
    m.clamp = *c;
    return m;
  }
  if (type == "task") {
    TaskEvent m;
    m.t_s = v.non_negative("t_s");
    m.cafe = v.at("cafe").nonempty_string();
    m.task = v.at("task").nonempty_string();
    const std::string e = v.at("event").string();
    if (e != "start" && e != "end") v.at("event").fail("must be \"start\" or \"end\"");
    m.start = e == "start";
    return m;
  }
  if (type == "fault") {
    Fault m;
    m.t_s = v.non_negative("t_s");
    m.cafe = v.at("cafe").string();
    m.code = v.at("code").nonempty_string();
    m.message = v.at("message").string();
    return m;
  }
  if (type == "tick" || type == "ack") {
    const double t_s = v.non_negative("t_s");
    const long long messages = v.at("messages").integer(0, std::numeric_limits<long long>::max());
    if (type == "tick") return Tick{t_s, messages};
    return Ack{t_s, messages};
  }
  v.at("type").fail("unknown message type \"" + type + "\"");
}

}  // namespace

Message message_from_json(const json& j, const std::string& source) {
  const JsonView v(j, source);
  v.expect_object();
  Message m = read_message(v);
  v.expect_all_read();  // any other key: refused with its path
  return m;
}

}  // namespace cafes::control
