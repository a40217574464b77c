#include "cafes/core/parallel.hpp"

#include "cafes/core/error.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <queue>
#include <thread>
#include <vector>

namespace cafes {

int resolve_jobs(int jobs) {
  if (jobs > 0) return jobs;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void parallel_for(std::size_t n, int jobs, const std::function<void(std::size_t)>& body) {
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      try {
        body(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const std::size_t threads = std::min<std::size_t>(n, static_cast<std::size_t>(resolve_jobs(jobs)));
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

void parallel_after(std::size_t n, const std::vector<std::vector<std::size_t>>& after, int jobs,
                    const std::function<void(std::size_t, int)>& body) {
  CAFES_REQUIRE(after.size() <= n, after.size() << " dependency lists for " << n << " calls");
  std::vector<int> waiting(n, 0);
  std::vector<std::vector<std::size_t>> unblocks(n);
  for (std::size_t i = 0; i < after.size(); ++i) {
    for (const std::size_t j : after[i]) {
      CAFES_REQUIRE(j < i, "call " << i << " waits for call " << j << " (must be an earlier one)");
      ++waiting[i];
      unblocks[j].push_back(i);
    }
  }
  const std::size_t threads = std::min<std::size_t>(n, static_cast<std::size_t>(resolve_jobs(jobs)));
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) body(i, 0);
    return;
  }
  std::priority_queue<std::size_t, std::vector<std::size_t>, std::greater<>> ready;
  for (std::size_t i = 0; i < n; ++i) {
    if (waiting[i] == 0) ready.push(i);
  }
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t finished = 0;
  bool failed = false;
  std::vector<std::exception_ptr> errors(n);
  auto worker = [&](int w) {
    std::unique_lock<std::mutex> lock(mutex);
    while (true) {
      changed.wait(lock, [&] { return failed || finished == n || !ready.empty(); });
      if (failed || finished == n) return;
      const std::size_t i = ready.top();
      ready.pop();
      lock.unlock();
      std::exception_ptr error;
      try {
        body(i, w);
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      ++finished;
      if (error) {
        errors[i] = error;
        failed = true;
      } else {
        for (const std::size_t k : unblocks[i]) {
          if (--waiting[k] == 0) ready.push(k);
        }
      }
      changed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker, static_cast<int>(t));
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace cafes
