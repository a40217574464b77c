#include "cafes/core/cancel.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace cafes {

namespace {
std::atomic<int> g_count{0};
std::atomic<int> g_signal{0};
std::atomic<void (*)()> g_cleanup{nullptr};
static_assert(std::atomic<int>::is_always_lock_free, "signal handlers need a lock-free flag");

extern "C" void on_interrupt(int sig) {
  if (g_count.fetch_add(1, std::memory_order_relaxed) > 0) {  // second signal: abort at once
    if (void (*f)() = g_cleanup.load()) f();
    ::_exit(128 + sig);
  }
  int none = 0;
  g_signal.compare_exchange_strong(none, sig, std::memory_order_relaxed);
}
}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking read returns EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void on_abort(void (*cleanup)()) { g_cleanup.store(cleanup); }

bool interrupted() { return g_count.load(std::memory_order_relaxed) > 0; }
int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }
void request_interrupt() { g_count.fetch_add(1, std::memory_order_relaxed); }
void clear_interrupt() {
  g_count.store(0, std::memory_order_relaxed);
  g_signal.store(0, std::memory_order_relaxed);
}
void throw_if_interrupted() {
  if (interrupted()) throw Interrupted();
}
void throw_if_interrupted(const std::function<bool()>& terminate, const char* what) {
  throw_if_interrupted();
  if (terminate && terminate()) throw Interrupted(what);
}

}  // namespace cafes
