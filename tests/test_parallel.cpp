// core/parallel.hpp: parallel_for and parallel_after run every call once, parallel_after
// only after the calls it waits for, and both rethrow the failure of the lowest index.
#include <catch2/catch.hpp>

#include <atomic>
#include <mutex>
#include <random>
#include <stdexcept>
#include <vector>

#include "cafes/core/parallel.hpp"

using namespace cafes;

TEST_CASE("parallel_for runs each index once and rethrows the lowest failing index", "[parallel]") {
  const int jobs = GENERATE(1, 2, 5);
  std::vector<std::atomic<int>> runs(100);
  parallel_for(runs.size(), jobs, [&](std::size_t i) { ++runs[i]; });
  for (const auto& r : runs) CHECK(r == 1);
  CHECK_THROWS_WITH(parallel_for(50, jobs, [](std::size_t i) { if (i == 7 || i == 31) throw std::runtime_error(std::to_string(i)); }),
                    "7");
}

TEST_CASE("parallel_after starts a call only after the calls it waits for", "[parallel]") {
  const int jobs = GENERATE(1, 2, 3, 8);
  std::mt19937 rng(GENERATE(1u, 2u, 3u));
  // A random partial order: call i waits for up to three earlier calls.
  const std::size_t n = 300;
  std::vector<std::vector<std::size_t>> after(n);
  for (std::size_t i = 1; i < n; ++i) {
    const int deps = std::uniform_int_distribution<int>(0, 3)(rng);
    for (int d = 0; d < deps; ++d) after[i].push_back(std::uniform_int_distribution<std::size_t>(0, i - 1)(rng));
  }
  std::mutex m;
  std::vector<int> started(n, -1), finished(n, -1), worker_of(n, -1);
  int clock = 0;
  std::atomic<int> running{0}, most_running{0};
  parallel_after(n, after, jobs, [&](std::size_t i, int w) {
    {
      std::lock_guard<std::mutex> lock(m);
      started[i] = clock++;
      worker_of[i] = w;
    }
    const int now = ++running;
    for (int seen = most_running; now > seen && !most_running.compare_exchange_weak(seen, now);) {}
    volatile double sink = 0;
    for (int k = 0; k < 2000; ++k) sink = sink + k;  // some work, so that calls overlap
    --running;
    std::lock_guard<std::mutex> lock(m);
    finished[i] = clock++;
  });
  for (std::size_t i = 0; i < n; ++i) {
    REQUIRE(started[i] >= 0);
    CHECK(worker_of[i] >= 0);
    CHECK(worker_of[i] < jobs);
    for (const std::size_t j : after[i]) CHECK(finished[j] < started[i]);
  }
  CHECK(most_running <= jobs);
}

TEST_CASE("parallel_after stops starting calls after a failure and rethrows the lowest index", "[parallel]") {
  const int jobs = GENERATE(1, 2, 4);
  const std::size_t n = 40;
  std::vector<std::vector<std::size_t>> after(n);
  for (std::size_t i = 1; i < n; ++i) after[i] = {i - 1};  // a chain: nothing runs after the failure
  std::atomic<int> calls{0};
  CHECK_THROWS_WITH(parallel_after(n, after, jobs, [&](std::size_t i, int) {
                      ++calls;
                      if (i == 9) throw std::runtime_error("nine");
                    }),
                    "nine");
  CHECK(calls == 10);
  CHECK_THROWS_AS(parallel_after(2, {{}, {1}}, jobs, [](std::size_t, int) {}), std::invalid_argument);  // waits for itself
}
