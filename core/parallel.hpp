#pragma once
/// Independent pieces of work on a few threads: `parallel_for(n, jobs, body)` runs
/// body(0) … body(n − 1), each exactly once, on min(jobs, n) threads (jobs ≤ 0: one per
/// hardware thread) that take the next index as they come free. The calls must not
/// share mutable state. Returns when all have finished; if any threw, rethrows the
/// exception of the lowest index (the others are dropped).
#include <cstddef>
#include <functional>
#include <vector>

namespace cafes {

void parallel_for(std::size_t n, int jobs, const std::function<void(std::size_t)>& body);

/// Work in a partial order: body(i, worker) for i = 0 … n − 1, each exactly once, where
/// i starts only after body(j) has finished for every j in after[i] (each j < i, so
/// 0, 1, … n − 1 in turn is one valid order; after may be shorter than n). Runs on
/// min(jobs, n) threads (jobs ≤ 0: one per hardware thread); of the ready calls the lowest
/// index goes first. `worker` (0 ≤ worker < threads) names the thread, for per-thread
/// accumulators. If a call throws, no further call starts, and once the running ones have
/// finished the exception of the lowest index is rethrown.
void parallel_after(std::size_t n, const std::vector<std::vector<std::size_t>>& after, int jobs,
                    const std::function<void(std::size_t, int)>& body);

/// The number of threads `jobs` asks for: jobs itself when > 0, else the hardware's
/// thread count (at least 1).
int resolve_jobs(int jobs);

}  // namespace cafes
