#include "sim/sample_clock.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::sim {

std::vector<double> SampleClock::instants(double end_s, Random& random) const {
  std::vector<double> t;
  const double period = 1.0 / rate_hz;
  const auto n = static_cast<std::size_t>(std::max(0.0, std::floor((end_s - start_s) * rate_hz)));
  t.reserve(n + 1);
  for (std::size_t k = 0; k <= n; ++k) {
    // Jitter is clipped below half a period so the order of samples never changes.
    const double jitter = std::clamp(random.normal(0, jitter_s), -0.4 * period, 0.4 * period);
    const double drop = random.uniform();
    const double at =
        std::clamp(start_s + static_cast<double>(k) * period + jitter, start_s, end_s);
    if (drop < drop_probability) continue;
    if (!t.empty() && at <= t.back()) continue;
    t.push_back(at);
  }
  return t;
}

}  // namespace traverse::sim
