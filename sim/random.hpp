#pragma once
// Deterministic random numbers: std::mt19937_64 for the bits, our own transforms for uniform and
// normal deviates so a seed gives the same walk with any standard library.
#include <cstdint>
#include <random>

namespace traverse::sim {

struct Random {
  // One independent stream per purpose (walk, accelerometer, GNSS, ...): changing how one sensor
  // draws does not change the walk.
  Random(std::uint64_t seed, std::uint64_t stream);

  double uniform();                      // [0, 1), 53 random bits
  double uniform(double lo, double hi);  // [lo, hi)
  double normal();                       // N(0, 1), Box–Muller
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  double sign() { return uniform() < 0.5 ? -1.0 : 1.0; }

 private:
  std::mt19937_64 bits_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace traverse::sim
