// A transport that hands every message passing through it to a callback (control/transport.hpp).
#include <utility>

#include "cafes/control/transport.hpp"

namespace cafes::control {

namespace {

class RecordingTransport final : public Transport {
 public:
  RecordingTransport(std::unique_ptr<Transport> inner, std::function<void(const Message&)> on_message)
      : inner_(std::move(inner)), on_message_(std::move(on_message)) {}
  void send(const Message& message) override {
    on_message_(message);
    inner_->send(message);
  }
  std::optional<Message> receive(double timeout_s) override {
    std::optional<Message> m = inner_->receive(timeout_s);
    if (m) on_message_(*m);
    return m;
  }

 private:
  std::unique_ptr<Transport> inner_;
  std::function<void(const Message&)> on_message_;
};

}  // namespace

std::unique_ptr<Transport> recording(std::unique_ptr<Transport> inner, std::function<void(const Message&)> on_message) {
  return std::make_unique<RecordingTransport>(std::move(inner), std::move(on_message));
}

}  // namespace cafes::control
