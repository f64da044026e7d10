#pragma once
// Reconstructions against the simulator's truth, shared by the end-to-end tests and the
// benchmarks.
#include <cmath>
#include <limits>

#include "engine/engine.hpp"
#include "sim/simulator.hpp"

namespace traverse::testing {

// The walker's true height above the start at t (the 10 Hz truth path).
inline double true_height(const sim::Truth& truth, double t) {
  if (truth.path.empty()) return 0;
  double u = truth.path.front().u_m;
  for (const auto& p : truth.path) {
    if (p.t > t) break;
    u = p.u_m;
  }
  return u - truth.path.front().u_m;
}

// The true step whose foot strike is nearest t (nullptr: no true step).
inline const sim::TruthStep* nearest_truth_step(const sim::Truth& truth, double t) {
  const sim::TruthStep* best = nullptr;
  for (const auto& ts : truth.steps)
    if (!best || std::abs(ts.t - t) < std::abs(best->t - t)) best = &ts;
  return best;
}

// Mean |azimuth error| of the reconstructed steps in [t0, t1] against the true steps, matched by
// time (both in time order); `count` receives the number of steps compared.
inline double mean_azimuth_error(const Reconstruction& r, const sim::Truth& truth, double t0,
                                 double t1 = std::numeric_limits<double>::infinity(),
                                 int* count = nullptr) {
  double sum = 0;
  int n = 0;
  std::size_t j = 0;
  for (const auto& s : r.steps) {
    while (j + 1 < truth.steps.size() &&
           std::abs(truth.steps[j + 1].t - s.t) < std::abs(truth.steps[j].t - s.t))
      ++j;
    if (s.t < t0 || s.t > t1 || truth.steps.empty()) continue;
    sum += std::abs(std::remainder(s.azimuth_deg - truth.steps[j].azimuth_deg, 360.0));
    ++n;
  }
  if (count) *count = n;
  return n ? sum / n : NAN;
}

}  // namespace traverse::testing
