#include "tests/bench/accuracy_position.hpp"

#include "engine/step.hpp"

std::pair<double, double> position_at(const std::vector<traverse::engine::Step>& steps, double t) {
  double e0 = 0, n0 = 0, t0 = -1e300;
  for (const auto& s : steps) {
    if (s.t >= t) {
      if (t0 < -1e299) {
        // before the first step: still at the start until the step began
        const double t_start = s.t - 1.0 / s.frequency_hz;
        const double g = t <= t_start ? 0.0 : (t - t_start) / (s.t - t_start);
        return {g * s.e_m, g * s.n_m};
      }
      const double f = s.t > t0 ? (t - t0) / (s.t - t0) : 0.0;
      return {e0 + f * (s.e_m - e0), n0 + f * (s.n_m - n0)};
    }
    e0 = s.e_m;
    n0 = s.n_m;
    t0 = s.t;
  }
  return {e0, n0};
}
