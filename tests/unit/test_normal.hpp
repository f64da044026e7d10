#pragma once
// Deterministic noise for the tests: SplitMix64 and Box–Muller, independent of the standard
// library's distributions (whose output differs between implementations).
#include <cmath>
#include <cstdint>
#include <numbers>

namespace traverse::testing {

struct Normal {
  std::uint64_t state;
  double uniform() {  // (0, 1]
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (static_cast<double>(z >> 11) + 1.0) / 9007199254740992.0;
  }
  double operator()() {
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }
};

}  // namespace traverse::testing
