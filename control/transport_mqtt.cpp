// Control messages through an MQTT broker with libmosquitto (control/transport.hpp).
#include <mosquitto.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "cafes/control/transport.hpp"
#include "cafes/core/error.hpp"

namespace cafes::control {

namespace {

using Clock = std::chrono::steady_clock;

struct MosquittoLib {
  MosquittoLib() { mosquitto_lib_init(); }
  ~MosquittoLib() { mosquitto_lib_cleanup(); }
};

void check_topic_part(const std::string& part, const std::string& what) {
  if (part.empty() || part.find_first_of("/+#") != std::string::npos) {
    throw InputError(what, "\"" + part + "\" cannot be part of an MQTT topic (empty, or contains /, + or #)");
  }
}

class MqttTransport final : public Transport {
 public:
  MqttTransport(const HostPort& broker, const std::string& rig, MqttRole role, double timeout_s)
      : rig_(rig), role_(role), prefix_("cafes/" + rig + "/") {
    static MosquittoLib lib;
    check_topic_part(rig, "rig name");
    mosq_ = mosquitto_new(nullptr, true, this);
    if (!mosq_) throw std::runtime_error("mosquitto_new failed");
    // Nagle's algorithm would hold small messages (telemetry, commands) for tens of ms
    mosquitto_int_option(mosq_, MOSQ_OPT_TCP_NODELAY, 1);
    mosquitto_message_callback_set(mosq_, &MqttTransport::on_message);
    mosquitto_connect_callback_set(mosq_, &MqttTransport::on_connect);
    mosquitto_disconnect_callback_set(mosq_, &MqttTransport::on_disconnect);
    if (role_ == MqttRole::executive) {
      const std::string will = to_json(End{}).dump();
      mosquitto_will_set(mosq_, (prefix_ + "executive").c_str(), static_cast<int>(will.size()), will.data(), 1, false);
    }
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    int rc;
    while ((rc = mosquitto_connect(mosq_, broker.host.c_str(), broker.port, 10)) != MOSQ_ERR_SUCCESS) {
      if (Clock::now() > deadline) {
        mosquitto_destroy(mosq_);
        throw TransportClosed("cannot connect to the MQTT broker at " + broker.host + ":" + std::to_string(broker.port) +
                              ": " + mosquitto_strerror(rc));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    mosquitto_loop_start(mosq_);
    std::unique_lock lock(mutex_);
    if (!cv_.wait_until(lock, deadline, [&] { return subscribed_ || closed_; }) || closed_) {
      lock.unlock();
      mosquitto_loop_stop(mosq_, true);
      mosquitto_destroy(mosq_);
      throw TransportClosed("the MQTT broker did not accept the session");
    }
  }

  ~MqttTransport() override {
    if (role_ == MqttRole::rig) publish("rig", "", 1, true);  // clear the retained hello
    mosquitto_disconnect(mosq_);
    mosquitto_loop_stop(mosq_, false);
    mosquitto_destroy(mosq_);
  }

  void send(const Message& message) override {
    const std::string payload = to_json(message).dump();
    if (const auto* h = std::get_if<Hello>(&message)) {
      for (const std::string& c : h->cafes) check_topic_part(c, "CAFE id");
      publish("rig", payload, 1, true);
    } else if (std::holds_alternative<Start>(message) || std::holds_alternative<End>(message) ||
               std::holds_alternative<Ack>(message)) {
      publish("executive", payload, 1, false);
    } else if (const auto* c = std::get_if<ClampMessage>(&message)) {
      publish(c->cafe + "/command", payload, 1, false);
    } else if (const auto* s = std::get_if<StopMessage>(&message)) {
      publish(s->cafe == "*" ? std::string("command") : s->cafe + "/command", payload, 1, false);
    } else if (const auto* t = std::get_if<Telemetry>(&message)) {
      publish(t->cafe + "/telemetry", payload, 0, false);
    } else if (const auto* e = std::get_if<TaskEvent>(&message)) {
      publish(e->cafe + "/task", payload, 1, false);
    } else if (std::holds_alternative<Tick>(message)) {
      publish("tick", payload, 1, false);
    } else {
      publish("fault", payload, 1, false);
    }
  }

  std::optional<Message> receive(double timeout_s) override {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return !queue_.empty() || closed_; });
    if (queue_.empty()) {
      if (closed_) throw TransportClosed("the MQTT session ended");
      return std::nullopt;
    }
    auto [topic, payload] = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    const std::string source = "mqtt " + topic;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(payload);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(source, std::string("not JSON: ") + e.what());
    }
    return message_from_json(j, source);
  }

 private:
  void publish(const std::string& sub, const std::string& payload, int qos, bool retain) {
    const std::string topic = prefix_ + sub;
    const int rc = mosquitto_publish(mosq_, nullptr, topic.c_str(), static_cast<int>(payload.size()),
                                     payload.empty() ? nullptr : payload.data(), qos, retain);
    if (rc != MOSQ_ERR_SUCCESS) throw TransportClosed(std::string("MQTT publish failed: ") + mosquitto_strerror(rc));
  }

  static void on_connect(mosquitto* m, void* self_ptr, int rc) {
    auto* self = static_cast<MqttTransport*>(self_ptr);
    if (rc != 0) {
      std::lock_guard lock(self->mutex_);
      self->closed_ = true;
      self->cv_.notify_all();
      return;
    }
    const std::string& p = self->prefix_;
    if (self->role_ == MqttRole::rig) {
      for (const std::string& t : {p + "executive", p + "+/command", p + "command", p + "+/task"}) {
        mosquitto_subscribe(m, nullptr, t.c_str(), 1);
      }
    } else {
      for (const std::string& t : {p + "rig", p + "+/telemetry", p + "fault", p + "tick"}) {
        mosquitto_subscribe(m, nullptr, t.c_str(), 1);
      }
    }
    std::lock_guard lock(self->mutex_);
    self->subscribed_ = true;
    self->cv_.notify_all();
  }

  static void on_disconnect(mosquitto*, void* self_ptr, int) {
    auto* self = static_cast<MqttTransport*>(self_ptr);
    std::lock_guard lock(self->mutex_);
    self->closed_ = true;
    self->cv_.notify_all();
  }

  static void on_message(mosquitto*, void* self_ptr, const mosquitto_message* msg) {
    auto* self = static_cast<MqttTransport*>(self_ptr);
    if (msg->payloadlen == 0) return;  // a cleared retained message
    std::lock_guard lock(self->mutex_);
    self->queue_.emplace_back(msg->topic, std::string(static_cast<const char*>(msg->payload), msg->payloadlen));
    self->cv_.notify_all();
  }

  std::string rig_;
  MqttRole role_;
  std::string prefix_;
  mosquitto* mosq_ = nullptr;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::pair<std::string, std::string>> queue_;
  bool subscribed_ = false, closed_ = false;
};

}  // namespace

std::unique_ptr<Transport> mqtt_connect(const HostPort& broker, const std::string& rig, MqttRole role, double timeout_s) {
  return std::make_unique<MqttTransport>(broker, rig, role, timeout_s);
}

}  // namespace cafes::control
