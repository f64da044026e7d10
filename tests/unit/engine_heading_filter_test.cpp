#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/heading_filter.hpp"

namespace traverse::engine {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The filter without its compass-error state: the offset and bias alone.
HeadingFilter two_state() {
  HeadingFilter f;
  f.settings.compass_error_sigma_deg = 0;
  return f;
}

TEST(HeadingFilter, InitialiseSetsOffsetAndBiasUncertainty) {
  HeadingFilter f = two_state();
  f.initialise(0.3, 0.1, true);
  EXPECT_TRUE(f.initialised);
  EXPECT_DOUBLE_EQ(f.o, 0.3);
  EXPECT_DOUBLE_EQ(f.b, 0.0);
  EXPECT_DOUBLE_EQ(f.p_oo, 0.01);
  EXPECT_DOUBLE_EQ(f.p_ob, 0.0);
  EXPECT_NEAR(f.p_bb, std::pow(0.3 * kDeg, 2), 1e-15);  // b̄ known from a still period
  EXPECT_DOUBLE_EQ(f.sigma_offset(), 0.1);

  HeadingFilter g = two_state();
  g.initialise(0.0, 0.1, false);
  EXPECT_NEAR(g.p_bb, std::pow(1.5 * kDeg, 2), 1e-15);  // no still period yet
}

TEST(HeadingFilter, PredictGrowsTheOffsetVarianceAsDocumented) {
  // σ0 = 0.1 rad, bias known, dt = 2 s:
  //   p_oo = σ0² + dt²·(0.3°)² + dt·(0.15°)² + dt³/3·(0.004°)²  = 0.010123383052 rad²
  //   p_ob = −dt·(0.3°)² − dt²/2·(0.004°)²                     = −5.484088332e-5
  //   p_bb = (0.3°)² + dt·(0.004°)²                             = 2.742531554e-5
  HeadingFilter f = two_state();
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
  HeadingFilter f = two_state();
  f.predict(5.0);
  EXPECT_EQ(f.p_oo, 0.0);
  f.initialise(0.0, 0.1, true);
  f.predict(0.0);
  f.predict(-1.0);
  EXPECT_DOUBLE_EQ(f.p_oo, 0.01);
}

TEST(HeadingFilter, UpdateMovesTheOffsetByTheKalmanGain) {
  // p_oo = 0.01, σz = 0.2: K = 0.01 / (0.01 + 0.04) = 0.2; z = 0.5 → o = 0.1, p_oo = 0.008.
  HeadingFilter f = two_state();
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
  HeadingFilter f = two_state();
  f.initialise(3.0, 0.1, true);
  EXPECT_NEAR(f.innovation(-3.0), 2 * kPi - 6.0, 1e-12);
  f.update(-3.0, 0.2);
  EXPECT_NEAR(f.o, 3.0 + 0.2 * (2 * kPi - 6.0), 1e-12);
}

TEST(HeadingFilter, UpdateThroughCorrelationCorrectsTheBias) {
  // After a prediction p_ob < 0, so a positive innovation (o larger than predicted) lowers b.
  HeadingFilter f = two_state();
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
  HeadingFilter f = two_state();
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
  HeadingFilter f = two_state();
  f.initialise(1.0, 5 * kDeg, false);
  for (int k = 1; k <= 100; ++k) {
    f.predict(0.5);
    f.update(1.0, 5 * kDeg);
  }
  EXPECT_NEAR(f.b, 0.0, 1e-12);
  EXPECT_NEAR(f.o, 1.0, 1e-12);
}

TEST(HeadingFilter, TheFirstCompassResidualTiesTheOffsetToTheCompassError) {
  // z = o + c + v: o = z − c − v is as uncertain as c and v together, and anti-correlated with c;
  // the next residual's innovation σ is that of v and the new white noise alone.
  HeadingFilter f;
  f.settings.compass_error_sigma_deg = 10;
  f.initialise(0.3, 0.1, true);
  const double sc2 = std::pow(10 * kDeg, 2);
  EXPECT_NEAR(f.p_oo, 0.01 + sc2, 1e-15);
  EXPECT_NEAR(f.p_oc, -sc2, 1e-15);
  EXPECT_NEAR(f.p_cc, sc2, 1e-15);
  EXPECT_NEAR(f.innovation_sigma(0.2), std::sqrt(0.01 + 0.04), 1e-12);
  EXPECT_NEAR(f.sigma_offset(), std::sqrt(0.01 + sc2), 1e-12);
}

TEST(HeadingFilter, TheCompassErrorDecorrelatesWithDistanceNotTime) {
  HeadingFilter f;
  f.settings.compass_error_sigma_deg = 10;
  f.settings.compass_error_length_m = 50;
  f.initialise(0.0, 0.1, true);
  f.c = 0.2;
  const double p_cc = f.p_cc;
  f.predict(30.0, 0.0);  // standing: the same place, the same error
  EXPECT_DOUBLE_EQ(f.c, 0.2);
  EXPECT_DOUBLE_EQ(f.p_cc, p_cc);
  f.predict(1.0, 50.0);  // one correlation length further: c decays by e⁻¹ towards 0
  EXPECT_NEAR(f.c, 0.2 / std::exp(1.0), 1e-15);
  // p_cc → φ² p_cc + σ_c² (1 − φ²) = σ_c² exactly when it started at σ_c²
  EXPECT_NEAR(f.p_cc, p_cc, 1e-15);
  EXPECT_NEAR(f.p_oc, -p_cc / std::exp(1.0), 1e-15);
}

TEST(HeadingFilter, AGridMeasurementCorrectsTheOffsetNotTheCompassError) {
  // The grid measures o itself: its innovation ignores c, and it does not move the offset when
  // it agrees with it, whatever the compass's error.
  HeadingFilter f;
  f.settings.compass_error_sigma_deg = 10;
  f.initialise(0.5, 0.1, true);
  f.c = 0.3;
  f.update_offset(0.5, 0.05);
  EXPECT_NEAR(f.o, 0.5, 1e-15);
  EXPECT_NEAR(f.c, 0.3, 1e-15);
  EXPECT_LT(f.p_oo, 0.05 * 0.05);
}

TEST(HeadingFilter, ManyStepsInTheSameFieldDoNotAverageTheSharedCompassErrorAway) {
  // 100 steps (50 m) of compass residuals: the white part of their errors averages out, the part
  // they share (σ_c over a correlation length of 200 m) does not, so the offset stays about as
  // uncertain as σ_c, where the two-state filter becomes sure of it to a few degrees.
  auto sigma_after_a_stretch = [](HeadingFilter f) {
    f.settings.compass_error_length_m = 200;
    f.initialise(0.0, 15 * kDeg, true);
    for (int k = 1; k <= 100; ++k) {
      f.predict(0.5, 0.5);
      f.update(0.0, 15 * kDeg);
    }
    return f.sigma_offset() / kDeg;
  };
  HeadingFilter three;
  three.settings.compass_error_sigma_deg = 10;
  EXPECT_LT(sigma_after_a_stretch(two_state()), 4.0);
  EXPECT_GT(sigma_after_a_stretch(three), 8.0);
  EXPECT_LT(sigma_after_a_stretch(three), 12.0);
}

TEST(HeadingFilter, ASharedCompassErrorAddedMidWalkStartsIndependentOfThePast) {
  // The engine adds c once the field proves bent: the offset keeps what it has learnt, and from
  // then on the compass's residuals cannot make it surer than σ_c allows.
  HeadingFilter f = two_state();
  f.initialise(0.4, 15 * kDeg, true);
  for (int k = 0; k < 20; ++k) {
    f.predict(0.5, 0.5);
    f.update(0.4, 15 * kDeg);
  }
  const double o = f.o, p_oo = f.p_oo;
  HeadingFilter without = f;
  f.add_compass_error(10 * kDeg);
  EXPECT_DOUBLE_EQ(f.o, o);
  EXPECT_DOUBLE_EQ(f.p_oo, p_oo);
  EXPECT_EQ(f.c, 0.0);
  EXPECT_EQ(f.p_oc, 0.0);
  EXPECT_NEAR(f.p_cc, std::pow(10 * kDeg, 2), 1e-15);
  EXPECT_NEAR(f.innovation_sigma(0.0), std::sqrt(p_oo + f.p_cc), 1e-15);
  for (int k = 0; k < 200; ++k) {
    for (HeadingFilter* h : {&f, &without}) {
      h->predict(0.5, 0.5);
      h->update(0.4, 15 * kDeg);
    }
  }
  // 3.6° when c is added; 200 steps later 2.1° without it, 7.4° with it.
  EXPECT_LT(without.sigma_offset(), std::sqrt(p_oo));
  EXPECT_GT(f.sigma_offset(), 2 * without.sigma_offset());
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
}  // namespace traverse::engine
