#pragma once
// The altitude profile of a reconstruction against the simulator's truth: what a walk's steps
// say about the height that the walk did not do (issue 27: one altitude datum per walk).
#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/step.hpp"
#include "sim/simulator.hpp"
#include "tests/sim_truth.hpp"

namespace traverse::testing {

// The ground's true height above the ellipsoid at t.
inline double true_ellipsoidal_height(const sim::Truth& truth, double t) {
  const double u0 = truth.path.empty() ? 0.0 : truth.path.front().u_m;
  return truth.h0 + u0 + true_height(truth, t);
}

// The largest step-to-step altitude change the walk did not make: |Δz − Δz_true| between
// consecutive steps. With `within_datum`, a pair whose datums differ is not compared (real
// time: the change of datum is not a change of height, and the profile is drawn broken there).
inline double max_false_altitude_step(const std::vector<engine::Step>& steps,
                                      const sim::Truth& truth, bool within_datum = false) {
  double worst = 0;
  for (std::size_t i = 1; i < steps.size(); ++i) {
    const engine::Step &a = steps[i - 1], &b = steps[i];
    if (within_datum && a.altitude_datum != b.altitude_datum) continue;
    const double truth_change = true_height(truth, b.t) - true_height(truth, a.t);
    worst = std::max(worst, std::abs(b.altitude_m - a.altitude_m - truth_change));
  }
  return worst;
}

}  // namespace traverse::testing
