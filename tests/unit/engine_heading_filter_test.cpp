#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/heading_filter.hpp"

namespace traverse {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

TEST(HeadingFilter, InitialiseSetsOffsetAndBiasUncertainty) {
  HeadingFilter f;
  f.initialise(0.3, 0.1, true);
  EXPECT_TRUE(f.initialised);
  EXPECT_DOUBLE_EQ(f.o, 0.3);
  EXPECT_DOUBLE_EQ(f.b, 0.0);
  EXPECT_DOUBLE_EQ(f.p_oo, 0.01);
  EXPECT_DOUBLE_EQ(f.p_ob, 0.0);
  EXPECT_NEAR(f.p_bb, std::pow(0.3 * kDeg, 2), 1e-15);  // b̄ known from a still period
  EXPECT_DOUBLE_EQ(f.sigma_offset(), 0.1);

  HeadingFilter g;
  g.initialise(0.0, 0.1, false);
  EXPECT_NEAR(g.p_bb, std::pow(1.5 * kDeg, 2), 1e-15);  // no still period yet
}

TEST(HeadingFilter, PredictGrowsTheOffsetVarianceAsDocumented) {
  // σ0 = 0.1 rad, bias known, dt = 2 s:
  //   p_oo = σ0² + dt²·(0.3°)² + dt·(0.15°)² + dt³/3·(0.004°)²  = 0.010123383052 rad²
  //   p_ob = −dt·(0.3°)² − dt²/2·(0.004°)²                     = −5.484088332e-5
  //   p_bb = (0.3°)² + dt·(0.004°)²                             = 2.742531554e-5
  HeadingFilter f;
  f.initialise(0.0, 0.1, true);
  f.b = 0.01;
  f.predict(2.0);
  EXPECT_NEAR(f.p_oo, 0.010123383052, 1e-12);
  EXPECT_NEAR(f.p_ob, -5.484088332e-5, 1e-14);
  EXPECT_NEAR(f.p_bb, 2.742531554e-5, 1e-14);
  EXPECT_NEAR(f.o, -0.02, 1e-15);  // o drifts by −b per second
  EXPECT_GT(f.sigma_offset(), 0.1);
}

TEST(HeadingFilter, PredictDoesNothingBeforeInitialisationOrForNonPositiveDt) {
  HeadingFilter f;
  f.predict(5.0);
  EXPECT_EQ(f.p_oo, 0.0);
  f.initialise(0.0, 0.1, true);
  f.predict(0.0);
  f.predict(-1.0);
  EXPECT_DOUBLE_EQ(f.p_oo, 0.01);
}

TEST(HeadingFilter, UpdateMovesTheOffsetByTheKalmanGain) {
  // p_oo = 0.01, σz = 0.2: K = 0.01 / (0.01 + 0.04) = 0.2; z = 0.5 → o = 0.1, p_oo = 0.008.
  HeadingFilter f;
  f.initialise(0.0, 0.1, true);
  EXPECT_NEAR(f.innovation(0.5), 0.5, 1e-15);
  EXPECT_NEAR(f.innovation_sigma(0.2), std::sqrt(0.05), 1e-15);
  f.update(0.5, 0.2);
  EXPECT_NEAR(f.o, 0.1, 1e-15);
  EXPECT_NEAR(f.p_oo, 0.008, 1e-15);
  EXPECT_EQ(f.b, 0.0);  // no correlation yet: the bias is not touched
}

TEST(HeadingFilter, UpdateAcrossPiTakesTheShortWay) {
  // o = 3.0, z = −3.0: the innovation is −6 + 2π = 0.2832, not −6; K = 0.2 → o = 3.0566.
  HeadingFilter f;
  f.initialise(3.0, 0.1, true);
  EXPECT_NEAR(f.innovation(-3.0), 2 * kPi - 6.0, 1e-12);
  f.update(-3.0, 0.2);
  EXPECT_NEAR(f.o, 3.0 + 0.2 * (2 * kPi - 6.0), 1e-12);
}

TEST(HeadingFilter, UpdateThroughCorrelationCorrectsTheBias) {
  // After a prediction p_ob < 0, so a positive innovation (o larger than predicted) lowers b.
  HeadingFilter f;
  f.initialise(0.0, 0.05, false);
  f.predict(1.0);
  ASSERT_LT(f.p_ob, 0.0);
  const double expected_kb = f.p_ob / (f.p_oo + 0.1 * 0.1);
  f.update(0.2, 0.1);
  EXPECT_NEAR(f.b, expected_kb * 0.2, 1e-15);
  EXPECT_LT(f.b, 0.0);
}

TEST(HeadingFilter, LearnsABiasFromResidualsDriftingAtAKnownRate) {
  // The compass residual z = ψc − ψg drifts as o does: o(t) = o0 − b·t. A residual drifting at
  // −0.5°/s means a vertical bias of +0.5°/s left in ψg.
  const double rate = 0.5 * kDeg;
  const double o0 = 0.2;
  HeadingFilter f;
  f.initialise(o0, 5 * kDeg, false);
  constexpr double dt = 0.5;
  for (int k = 1; k <= 240; ++k) {
    f.predict(dt);
    f.update(o0 - rate * k * dt, 5 * kDeg);
  }
  EXPECT_NEAR(f.b / kDeg, 0.5, 0.02);
  EXPECT_NEAR(f.o, o0 - rate * 120.0, 0.5 * kDeg);
  EXPECT_LT(f.sigma_offset(), 5 * kDeg);
}

TEST(HeadingFilter, ZeroDriftLeavesNoBias) {
  HeadingFilter f;
  f.initialise(1.0, 5 * kDeg, false);
  for (int k = 1; k <= 100; ++k) {
    f.predict(0.5);
    f.update(1.0, 5 * kDeg);
  }
  EXPECT_NEAR(f.b, 0.0, 1e-12);
  EXPECT_NEAR(f.o, 1.0, 1e-12);
}

TEST(WrapAngle, WrapPiEdgeCases) {
  EXPECT_EQ(wrap_pi(0.0), 0.0);
  EXPECT_EQ(wrap_pi(kPi), kPi);   // the interval is (−π, π]
  EXPECT_EQ(wrap_pi(-kPi), kPi);  // −π itself is excluded
  EXPECT_NEAR(wrap_pi(2 * kPi), 0.0, 1e-15);
  EXPECT_NEAR(wrap_pi(-2 * kPi), 0.0, 1e-15);
  EXPECT_NEAR(wrap_pi(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(-1.5 * kPi), 0.5 * kPi, 1e-15);
  EXPECT_NEAR(wrap_pi(1.5 * kPi), -0.5 * kPi, 1e-15);
  EXPECT_NEAR(wrap_pi(100.0), 100.0 - 32 * kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(-100.0), -100.0 + 32 * kPi, 1e-12);
}

TEST(WrapAngle, WrapPiStaysInRangeAndKeepsTheAngle) {
  for (int i = -2000; i <= 2000; ++i) {
    const double a = i * 0.0137 * kPi;
    const double w = wrap_pi(a);
    ASSERT_GT(w, -kPi) << a;
    ASSERT_LE(w, kPi) << a;
    ASSERT_NEAR(std::remainder(w - a, 2 * kPi), 0.0, 1e-12) << a;
  }
}

TEST(WrapAngle, Wrap2PiEdgeCases) {
  EXPECT_EQ(wrap_2pi(0.0), 0.0);
  EXPECT_NEAR(wrap_2pi(2 * kPi), 0.0, 1e-15);
  EXPECT_NEAR(wrap_2pi(-kPi / 2), 1.5 * kPi, 1e-15);
  EXPECT_NEAR(wrap_2pi(7 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_2pi(-7 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_2pi(359.5 * kDeg) / kDeg, 359.5, 1e-12);
  for (int i = -2000; i <= 2000; ++i) {
    const double a = i * 0.0137 * kPi;
    const double w = wrap_2pi(a);
    ASSERT_GE(w, 0.0) << a;
    ASSERT_LT(w, 2 * kPi) << a;
    ASSERT_NEAR(std::remainder(w - a, 2 * kPi), 0.0, 1e-12) << a;
  }
}

TEST(WrapAngle, Wrap2PiOfATinyNegativeAngleIsBelowTwoPi) {
  // fmod(−1e−17, 2π) = −1e−17, and −1e−17 + 2π rounds to 2π exactly: outside [0, 2π).
  const double w = wrap_2pi(-1e-17);
  EXPECT_LT(w, 2 * kPi);
  EXPECT_GE(w, 0.0);
}

}  // namespace
}  // namespace traverse
