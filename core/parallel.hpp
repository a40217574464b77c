#pragma once
/// Independent pieces of work on a few threads: `parallel_for(n, jobs, body)` runs
/// body(0) … body(n − 1), each exactly once, on min(jobs, n) threads (jobs ≤ 0: one per
/// hardware thread) that take the next index as they come free. The calls must not
/// share mutable state. Returns when all have finished; if any threw, rethrows the
/// exception of the lowest index (the others are dropped).
#include <cstddef>
#include <functional>

namespace cafes {

void parallel_for(std::size_t n, int jobs, const std::function<void(std::size_t)>& body);

/// The number of threads `jobs` asks for: jobs itself when > 0, else the hardware's
/// thread count (at least 1).
int resolve_jobs(int jobs);

}  // namespace cafes
