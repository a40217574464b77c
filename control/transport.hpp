#pragma once
/// Two transports for the control messages (control/protocol.hpp), docs/control.md:
/// - TCP: JSON lines (one message per line) over one TCP connection; the rig listens, the
///   executive connects. Addresses are HOST:PORT (IPv4 literal or localhost); port 0 on
///   the listening side takes a free port (reported through `on_listening`).
/// - MQTT through a broker (libmosquitto), topics per rig and CAFE:
///     cafes/<rig>/rig                 hello (retained)             rig → executive
///     cafes/<rig>/executive           start, end (also the will),  executive → rig
///                                     ack (lock-step)
///     cafes/<rig>/tick                tick (lock-step)             rig → executive
///     cafes/<rig>/<cafe>/command      clamp, stop                  executive → rig
///     cafes/<rig>/command             stop "*"                     executive → rig
///     cafes/<rig>/<cafe>/task         task events                  executive → rig
///     cafes/<rig>/<cafe>/telemetry    telemetry (QoS 0)            rig → executive
///     cafes/<rig>/fault               faults                       rig → executive
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "cafes/control/protocol.hpp"

namespace cafes::control {

/// The peer is gone (TCP connection closed, or the MQTT session ended).
struct TransportClosed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual void send(const Message& message) = 0;
  /// Waits up to `timeout_s` wall seconds for the next message; nullopt on time-out.
  /// Throws TransportClosed when the peer is gone, InputError on a malformed message.
  virtual std::optional<Message> receive(double timeout_s) = 0;
};

struct HostPort {
  std::string host;
  int port = 0;
};
/// Parses "HOST:PORT" (port 0..65535); InputError naming `option` otherwise.
HostPort parse_host_port(const std::string& text, const std::string& option);

/// Listens on `address`, calls on_listening(port) once bound, then waits (up to
/// accept_timeout_s wall seconds) for one client.
std::unique_ptr<Transport> tcp_accept(const HostPort& address, const std::function<void(int port)>& on_listening,
                                      double accept_timeout_s);
/// Connects to a listening rig (retrying until timeout_s wall seconds have passed).
std::unique_ptr<Transport> tcp_connect(const HostPort& address, double timeout_s);

/// `inner` with every message it sends and every message it receives handed to `on_message`
/// first (in the order they pass; a transcript of the link).
std::unique_ptr<Transport> recording(std::unique_ptr<Transport> inner, std::function<void(const Message&)> on_message);

enum class MqttRole { rig, executive };
/// Connects to the broker at `broker` as the rig's or the executive's side of `rig`.
std::unique_ptr<Transport> mqtt_connect(const HostPort& broker, const std::string& rig, MqttRole role,
                                        double timeout_s);

}  // namespace cafes::control
