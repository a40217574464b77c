#pragma once
/// How many seeded random instances a randomized test runs: all of them in a normal build, the
/// first quarter in the sanitizer build (which runs 20-40x slower). The seeds stay the same.
namespace cafes::test {

inline int random_instances(int full) {
#ifdef CAFES_SANITIZED
  return full / 4 > 0 ? full / 4 : 1;
#else
  return full;
#endif
}

}  // namespace cafes::test
