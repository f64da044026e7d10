// The backward pass over the heading filter's records (heading_smoother.hpp): the first steps of
// a walk get the compass of the whole walk, with and without the shared compass-error state.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "engine/heading_filter.hpp"
#include "engine/heading_smoother.hpp"

namespace traverse::engine {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Walk {
  std::vector<Step> steps;
  std::vector<HeadingRecord> records;
};

// A straight walk north (ψ_g = 0, true offset 0) of 200 steps; the compass residual carries a
// deterministic ±20° zigzag, so the real-time offset wanders and the smoothed one need not.
Walk walk(double sigma_c_deg) {
  HeadingFilter f;
  f.settings.compass_error_sigma_deg = sigma_c_deg;
  Walk run;
  for (int k = 0; k < 200; ++k) {
    const double z = (k % 7 < 3 ? 20.0 : -15.0) * kDeg;
    HeadingRecord r;
    r.valid = true;
    if (k == 0) {
      f.initialise(z, 15 * kDeg, true);
      f.save(r.o_pred, r.b_pred, r.c_pred, r.p_pred);
    } else {
      r.dt = 0.5;
      r.phi = f.compass_error_decay(0.7);
      f.predict(0.5, 0.7);
      f.save(r.o_pred, r.b_pred, r.c_pred, r.p_pred);
      f.update(z, 15 * kDeg);
    }
    f.save(r.o, r.b, r.c, r.p);
    Step s;
    s.index = k;
    s.t = 0.5 * k;
    s.length_m = 0.7;
    s.sigma_length_m = 0.05;
    s.azimuth_deg = wrap_2pi(f.o) / kDeg;
    s.sigma_azimuth_deg = f.sigma_offset() / kDeg;
    run.steps.push_back(s);
    run.records.push_back(r);
  }
  return run;
}

double azimuth_error_deg(const Step& s) {
  return std::abs(wrap_pi(s.azimuth_deg * kDeg)) / kDeg;
}

TEST(HeadingSmoother, TheFirstStepsGetTheWholeWalksCompass) {
  for (const double sigma_c : {0.0, 10.0}) {
    Walk run = walk(sigma_c);
    // The zigzag's mean is +0.3°: the filtered first step sits on its first residual (20°).
    const double filtered = azimuth_error_deg(run.steps[0]);
    smooth_headings(run.steps, run.records);
    const double smoothed = azimuth_error_deg(run.steps[0]);
    EXPECT_GT(filtered, 15.0) << sigma_c;
    EXPECT_LT(smoothed, 3.0) << sigma_c;
    // The positions follow the smoothed azimuths: 200 steps of 0.7 m north, hardly any east.
    EXPECT_NEAR(run.steps.back().n_m, 140.0, 1.0) << sigma_c;
    EXPECT_LT(std::abs(run.steps.back().e_m), 3.0) << sigma_c;
    // The smoothed σ is never above the filtered one.
    EXPECT_LE(run.steps[0].sigma_azimuth_deg, std::sqrt(run.records[0].p[0]) / kDeg + 1e-9);
  }
}

TEST(HeadingSmoother, ABrokenChainStartsAgainFromTheFilter) {
  Walk run = walk(10.0);
  run.records[100].valid = false;  // no filter there: that step keeps its own azimuth
  const double kept = run.steps[100].azimuth_deg;
  smooth_headings(run.steps, run.records);
  EXPECT_EQ(run.steps[100].azimuth_deg, kept);
  EXPECT_LT(azimuth_error_deg(run.steps[0]), 3.0);
  EXPECT_LT(azimuth_error_deg(run.steps[150]), 3.0);
}

}  // namespace
}  // namespace traverse::engine
