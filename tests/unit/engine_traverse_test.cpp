#include <gtest/gtest.h>

#include "tests/unit/test_normal.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "engine/traverse.hpp"

namespace traverse::engine {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

TEST(TraverseLeg, EmptyTraverseIsAtTheOriginWithoutUncertainty) {
  const Traverse t;
  EXPECT_EQ(t.e, 0.0);
  EXPECT_EQ(t.n, 0.0);
  EXPECT_EQ(t.var_e, 0.0);
  EXPECT_EQ(t.var_n, 0.0);
  EXPECT_EQ(t.cov_en, 0.0);
  EXPECT_EQ(t.distance_m, 0.0);
}

TEST(TraverseLeg, OneMetreDueEast) {
  Traverse t;
  t.add({1.0, 0.0, 90 * kDeg, 0.0});
  EXPECT_NEAR(t.e, 1.0, 1e-15);
  EXPECT_NEAR(t.n, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(t.distance_m, 1.0);
}

TEST(TraverseLeg, CardinalLegsCloseTheSquare) {
  // North 3, east 3, south 3, west 3: back at the start, 12 m walked.
  Traverse t;
  for (double az : {0.0, 90.0, 180.0, 270.0}) t.add({3.0, 0.0, az * kDeg, 0.0});
  EXPECT_NEAR(t.e, 0.0, 1e-12);
  EXPECT_NEAR(t.n, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.distance_m, 12.0);
}

TEST(TraverseLeg, VarianceLawHandComputed) {
  // d = 2 m at α = 30°, σd = 0.1 m, σα = 0.1 rad; sin α = 1/2, cos α = √3/2:
  //   σE² = sin²α σd² + d² cos²α σα² = 0.25·0.01 + 4·0.75·0.01 = 0.0325
  //   σN² = cos²α σd² + d² sin²α σα² = 0.75·0.01 + 4·0.25·0.01 = 0.0175
  //   σEN = s·c·σd² − d²·s·c·σα² = (√3/4)(0.01 − 0.04) = −0.0129903811
  Traverse t;
  t.add({2.0, 0.1, 30 * kDeg, 0.1});
  EXPECT_NEAR(t.e, 1.0, 1e-12);
  EXPECT_NEAR(t.n, std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(t.var_e, 0.0325, 1e-12);
  EXPECT_NEAR(t.var_n, 0.0175, 1e-12);
  EXPECT_NEAR(t.cov_en, -0.0129903811, 1e-10);

  // A second leg, 1 m due south with σd = 0.2 and a perfect azimuth, adds 0.04 to σN² only:
  // the variances accumulate (σ² = σ²_prev + ...).
  t.add({1.0, 0.2, 180 * kDeg, 0.0});
  EXPECT_NEAR(t.n, std::sqrt(3.0) - 1.0, 1e-12);
  EXPECT_NEAR(t.var_e, 0.0325, 1e-12);
  EXPECT_NEAR(t.var_n, 0.0575, 1e-12);
  EXPECT_NEAR(t.cov_en, -0.0129903811, 1e-10);
  EXPECT_DOUBLE_EQ(t.distance_m, 3.0);
}

TEST(TraverseLeg, AzimuthErrorGrowsAcrossTheLegWithItsLength) {
  // A leg due north with only an azimuth error spreads east by d·σα: 5 m · 0.02 rad = 0.1 m.
  Traverse t;
  t.add({5.0, 0.0, 0.0, 0.02});
  EXPECT_NEAR(t.var_e, 0.01, 1e-12);
  EXPECT_NEAR(t.var_n, 0.0, 1e-15);
  EXPECT_NEAR(t.cov_en, 0.0, 1e-15);
}

using traverse::testing::Normal;

// Simulates `runs` noisy traverses over `legs` and compares the end point's sample mean and
// covariance with the propagated ones.
void expect_monte_carlo_matches(const std::vector<TraverseLeg>& legs, Normal& rng) {
  Traverse propagated;
  for (const auto& l : legs) propagated.add(l);

  constexpr int kRuns = 20000;
  double se = 0, sn = 0, see = 0, snn = 0, sen = 0;
  for (int r = 0; r < kRuns; ++r) {
    double e = 0, n = 0;
    for (const auto& l : legs) {
      const double d = l.length_m + l.sigma_length_m * rng();
      const double a = l.azimuth_rad + l.sigma_azimuth_rad * rng();
      e += d * std::sin(a);
      n += d * std::cos(a);
    }
    se += e;
    sn += n;
    see += e * e;
    snn += n * n;
    sen += e * n;
  }
  const double me = se / kRuns, mn = sn / kRuns;
  const double var_e = (see - kRuns * me * me) / (kRuns - 1);
  const double var_n = (snn - kRuns * mn * mn) / (kRuns - 1);
  const double cov_en = (sen - kRuns * me * mn) / (kRuns - 1);

  // The mean end point is the nominal one (bias of order σα²/2 · distance, ≈ 1 mm here).
  EXPECT_NEAR(me, propagated.e, 0.02);
  EXPECT_NEAR(mn, propagated.n, 0.02);
  // The sampling error of a variance from 20000 runs is ≈ 1 %.
  EXPECT_NEAR(var_e / propagated.var_e, 1.0, 0.05);
  EXPECT_NEAR(var_n / propagated.var_n, 1.0, 0.05);
  EXPECT_NEAR(cov_en, propagated.cov_en, 0.05 * std::sqrt(propagated.var_e * propagated.var_n));
}

TEST(TraverseMonteCarlo, RandomAzimuthsMatchThePropagatedCovariance) {
  // 20 legs at random azimuths; σα = 2° keeps the first-order propagation valid.
  Normal rng{20240611};
  std::vector<TraverseLeg> legs;
  for (int i = 0; i < 20; ++i)
    legs.push_back({0.6 + 0.4 * rng.uniform(), 0.05, 2 * kPi * rng.uniform(), 2 * kDeg});
  expect_monte_carlo_matches(legs, rng);
}

TEST(TraverseMonteCarlo, CorrelatedTraverseMatchesThePropagatedCovariance) {
  // All legs towards the north-east (20°–70°): E and N errors are strongly correlated, so the
  // covariance term is tested with a value far from zero.
  Normal rng{77};
  std::vector<TraverseLeg> legs;
  for (int i = 0; i < 20; ++i)
    legs.push_back({0.6 + 0.4 * rng.uniform(), 0.08, (20 + 50 * rng.uniform()) * kDeg, 2 * kDeg});
  Traverse t;
  for (const auto& l : legs) t.add(l);
  ASSERT_GT(t.cov_en, 0.3 * std::sqrt(t.var_e * t.var_n));
  expect_monte_carlo_matches(legs, rng);
}

TEST(TraversePositionUpdate, HandComputedDiagonal) {
  Traverse t;
  t.var_e = 4;
  t.var_n = 1;
  const auto shift = t.update_position(10, 10, 1.0);
  EXPECT_NEAR(shift.e_m, 8.0, 1e-12);  // K = 4/5 east, 1/2 north
  EXPECT_NEAR(shift.n_m, 5.0, 1e-12);
  EXPECT_NEAR(t.e, 8.0, 1e-12);
  EXPECT_NEAR(t.var_e, 0.8, 1e-12);
  EXPECT_NEAR(t.var_n, 0.5, 1e-12);
  EXPECT_NEAR(t.cov_en, 0.0, 1e-12);
}

TEST(TraversePositionUpdate, CorrelatedMatchesTheInformationForm) {
  // P⁺⁻¹ = P⁻¹ + R⁻¹ and x⁺ = P⁺ (P⁻¹ x + R⁻¹ z)
  Traverse t;
  t.e = 3;
  t.n = -2;
  t.var_e = 5;
  t.var_n = 2;
  t.cov_en = 1.5;
  const double r = 0.7 * 0.7;
  const double det = 5 * 2 - 1.5 * 1.5;
  const double ie = 2 / det + 1 / r, in = 5 / det + 1 / r, ien = -1.5 / det;
  const double d2 = ie * in - ien * ien;
  const double pe = in / d2, pn = ie / d2, pen = -ien / d2;
  const double ze = 7, zn = 1;
  const double be = (2 / det) * 3 + (-1.5 / det) * -2 + ze / r;
  const double bn = (-1.5 / det) * 3 + (5 / det) * -2 + zn / r;
  t.update_position(ze, zn, 0.7);
  EXPECT_NEAR(t.var_e, pe, 1e-12);
  EXPECT_NEAR(t.var_n, pn, 1e-12);
  EXPECT_NEAR(t.cov_en, pen, 1e-12);
  EXPECT_NEAR(t.e, pe * be + pen * bn, 1e-12);
  EXPECT_NEAR(t.n, pen * be + pn * bn, 1e-12);
}

TEST(TraversePositionUpdate, WhatCameBeforeTheAnchorIsNotCorrected) {
  // Steps walked before the anchor left 100 m² behind it; since the anchor the traverse has
  // grown by 4 and 1 m². A fix weighs against those alone: the hand-computed case above.
  Traverse t;
  t.var_e = 100;
  t.var_n = 100;
  t.cov_en = 30;
  t.tie_to_anchor();
  t.var_e += 4;
  t.var_n += 1;
  EXPECT_NEAR(t.relative_var_e(), 4.0, 1e-12);
  EXPECT_NEAR(t.relative_cov_en(), 0.0, 1e-12);
  const auto shift = t.update_position(10, 10, 1.0);
  EXPECT_NEAR(shift.e_m, 8.0, 1e-12);
  EXPECT_NEAR(shift.n_m, 5.0, 1e-12);
  // The summit keeps the cumulative covariance (the anchor's is subtracted when it is placed).
  EXPECT_NEAR(t.var_e, 100.8, 1e-12);
  EXPECT_NEAR(t.var_n, 100.5, 1e-12);
  EXPECT_NEAR(t.cov_en, 30.0, 1e-12);
}

TEST(TraversePositionUpdate, ACertainTraverseDoesNotMove) {
  Traverse t;  // no uncertainty yet: the fix has nothing to correct
  const auto shift = t.update_position(30, 30, 5);
  EXPECT_EQ(shift.e_m, 0.0);
  EXPECT_EQ(t.e, 0.0);
}

}  // namespace
}  // namespace traverse::engine
