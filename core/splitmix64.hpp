#pragma once
/// SplitMix64: a small, fast random generator that gives the same stream on every platform
/// (the std distributions do not), for seeded instance generators in tests and benchmarks.
#include <cstdint>

namespace cafes {

struct SplitMix64 {
  std::uint64_t s;  ///< state; `SplitMix64 g{seed}`
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * static_cast<double>(next() >> 11) / 9007199254740992.0; }
  /// Uniform integer in [0, n), n >= 1.
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  /// Uniform integer in [a, b].
  int in(int a, int b) { return a + static_cast<int>(next() % static_cast<std::uint64_t>(b - a + 1)); }
  /// True with probability p (in steps of 0.001).
  bool chance(double p) { return static_cast<double>(next() % 1000) < p * 1000; }
};

}  // namespace cafes
