// JSON lines over TCP (control/transport.hpp).
#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include <nlohmann/json.hpp>

#include "cafes/control/transport.hpp"
#include "cafes/core/cancel.hpp"
#include "cafes/core/error.hpp"

namespace cafes::control {

namespace {

using Clock = std::chrono::steady_clock;

sockaddr_in resolve(const HostPort& a) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(a.host.c_str(), nullptr, &hints, &res) != 0 || !res) {
    throw InputError(a.host, "not an IPv4 address or a known host name");
  }
  sockaddr_in sa = *reinterpret_cast<sockaddr_in*>(res->ai_addr);
  freeaddrinfo(res);
  sa.sin_port = htons(static_cast<uint16_t>(a.port));
  return sa;
}

class TcpTransport final : public Transport {
 public:
  explicit TcpTransport(int fd) : fd_(fd) {
    const int one = 1;
    setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  ~TcpTransport() override { ::close(fd_); }

  void send(const Message& message) override {
    const std::string line = to_json(message).dump() + "\n";
    std::size_t off = 0;
    while (off < line.size()) {
      const ssize_t w = ::send(fd_, line.data() + off, line.size() - off, MSG_NOSIGNAL);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) throw TransportClosed("TCP peer closed the connection");
      off += static_cast<std::size_t>(w);
    }
  }

  std::optional<Message> receive(double timeout_s) override {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      const std::size_t nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        const std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        if (line.empty()) continue;
        nlohmann::json j;
        try {
          j = nlohmann::json::parse(line);
        } catch (const nlohmann::json::exception& e) {
          throw InputError("tcp message " + std::to_string(++received_), std::string("not JSON: ") + e.what());
        }
        return message_from_json(j, "tcp message " + std::to_string(++received_));
      }
      if (closed_) throw TransportClosed("TCP peer closed the connection");
      const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, left > 0 ? static_cast<int>(left * 1000) + 1 : 0);
      if (r < 0 && errno == EINTR) continue;
      if (r == 0) {
        if (left <= 0) return std::nullopt;
        continue;
      }
      char buf[65536];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        closed_ = true;
        continue;
      }
      buffer_.append(buf, static_cast<std::size_t>(n));
      if (buffer_.size() > (1u << 24)) throw InputError("tcp", "a message longer than 16 MiB");
    }
  }

 private:
  int fd_;
  std::string buffer_;
  bool closed_ = false;
  long long received_ = 0;
};

}  // namespace

HostPort parse_host_port(const std::string& text, const std::string& option) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) throw InputError(option, "must be HOST:PORT, got \"" + text + "\"");
  HostPort hp;
  hp.host = text.substr(0, colon);
  const std::string port = text.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos) {
    throw InputError(option, "the port must be a number in [0, 65535], got \"" + port + "\"");
  }
  hp.port = std::stoi(port);
  if (hp.port > 65535) throw InputError(option, "the port must be in [0, 65535], got " + port);
  return hp;
}

std::unique_ptr<Transport> tcp_accept(const HostPort& address, const std::function<void(int)>& on_listening,
                                      double accept_timeout_s) {
  const sockaddr_in sa = resolve(address);
  const int lfd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (lfd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  setsockopt(lfd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(lfd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0 || ::listen(lfd, 1) != 0) {
    const std::string why = std::strerror(errno);
    ::close(lfd);
    throw InputError("--listen", "cannot listen on " + address.host + ":" + std::to_string(address.port) + ": " + why);
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  getsockname(lfd, reinterpret_cast<sockaddr*>(&bound), &len);
  on_listening(ntohs(bound.sin_port));
  pollfd p{lfd, POLLIN, 0};
  int r;
  do {
    r = ::poll(&p, 1, static_cast<int>(accept_timeout_s * 1000));
    if (r < 0 && errno == EINTR && interrupted()) {  // a signal to stop (core/cancel.hpp)
      ::close(lfd);
      throw Interrupted();
    }
  } while (r < 0 && errno == EINTR);
  if (r <= 0) {
    ::close(lfd);
    throw TransportClosed("no client connected within " + std::to_string(accept_timeout_s) + " s");
  }
  const int fd = ::accept(lfd, nullptr, nullptr);
  ::close(lfd);
  if (fd < 0) throw std::runtime_error(std::string("accept: ") + std::strerror(errno));
  return std::make_unique<TcpTransport>(fd);
}

std::unique_ptr<Transport> tcp_connect(const HostPort& address, double timeout_s) {
  const sockaddr_in sa = resolve(address);
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) == 0) return std::make_unique<TcpTransport>(fd);
    const std::string why = std::strerror(errno);
    ::close(fd);
    if (Clock::now() > deadline) {
      throw TransportClosed("cannot connect to " + address.host + ":" + std::to_string(address.port) + ": " + why);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace cafes::control
