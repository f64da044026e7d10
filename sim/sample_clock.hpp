#pragma once
// When a sensor delivers samples: its own start, a nominal rate, timing jitter and the odd lost
// sample, as on a real phone where every stream has its own clock.
#include <vector>

#include "sim/random.hpp"

namespace traverse::sim {

struct SampleClock {
  double rate_hz = 100;
  double start_s = 0;
  double jitter_s = 0.0004;  // σ of each timestamp about its nominal instant
  double drop_probability = 0.001;

  // Strictly increasing instants in [start_s, end_s].
  std::vector<double> instants(double end_s, Random& random) const;
};

}  // namespace traverse::sim
