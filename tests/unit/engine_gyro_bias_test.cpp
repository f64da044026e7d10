#include <gtest/gtest.h>

#include "tests/unit/test_normal.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>

#include "engine/gyro_bias.hpp"

namespace traverse::engine {
namespace {

constexpr double kPi = std::numbers::pi;

using traverse::testing::Normal;

// A device on a table or on a walker, sampled at 100 Hz; each call feeds [t0, t1). The
// gyroscope's clock is `gyro_lag_s` behind the accelerometer's, as on most phones.
struct Rig {
  double gyro_lag_s = 0.005;
  StillDetector still;
  GyroBias bias;
  Normal noise{7};
  Vec3 true_bias{0.01, -0.02, 0.005};
  int still_samples = 0;

  void run(double t0, double t1, bool moving) {
    for (int i = 0; t0 + i * 0.01 < t1 - 1e-9; ++i) {
      const double t = t0 + i * 0.01;
      Vec3 f{0.02 * noise(), 0.02 * noise(), 9.81 + 0.02 * noise()};
      Vec3 w = true_bias + Vec3{0.005 * noise(), 0.005 * noise(), 0.005 * noise()};
      if (moving) {  // a walking gait and the body's sway
        const double ph = 2 * kPi * 1.8 * t;
        f = f + Vec3{0.8 * std::sin(ph), 1.2 * std::cos(ph), 2.5 * std::sin(ph)};
        w = w + Vec3{0.6 * std::sin(ph), 0.4 * std::cos(ph), 0.3 * std::sin(0.5 * ph)};
      }
      const double tg = t + gyro_lag_s;
      still.update_accel(t, f);
      still.update_gyro(tg, w);
      const bool s = still.still(tg);
      still_samples += s;
      bias.update(tg, w, s);
    }
  }
};

TEST(StillDetector, TableIsStillAfterSettlingAndWalkingIsNot) {
  Rig rig;
  rig.run(0, 0.5, false);
  EXPECT_FALSE(rig.still.still(0.49));  // the settling time has not passed yet
  rig.run(0.5, 3, false);
  EXPECT_TRUE(rig.still.still(2.99));
  rig.run(3, 4, true);
  EXPECT_FALSE(rig.still.still(3.99));
  EXPECT_LT(rig.still.still_since, 0);
}

TEST(StillDetector, SharedTimestampsAreStillToo) {
  // Many loggers stamp an accelerometer and a gyroscope sample with the same time.
  Rig rig;
  rig.gyro_lag_s = 0;
  rig.run(0, 5, false);
  EXPECT_TRUE(rig.still.still(4.99));
}

TEST(StillDetector, SteadyTurnIsNotStill) {
  // A noiseless turn at 0.5 rad/s: no fluctuation at all, but the device is rotating.
  StillDetector s;
  for (int i = 0; i < 500; ++i) {
    const double t = i * 0.01;
    s.update_accel(t, {0, 0, 9.81});
    s.update_gyro(t + 0.005, {0, 0, 0.5});
  }
  EXPECT_FALSE(s.still(4.99));
}

TEST(StillDetector, AccelerometerAloneCanJudge) {
  StillDetector s;
  for (int i = 0; i < 300; ++i) s.update_accel(i * 0.01, {0, 0, 9.81});
  EXPECT_TRUE(s.still(2.99));
}

TEST(GyroBias, StillPeriodRecoversTheBias) {
  Rig rig;
  rig.run(0, 5, false);
  EXPECT_FALSE(rig.bias.known);  // the period is still open
  rig.run(5, 6, true);           // moving again closes it
  ASSERT_TRUE(rig.bias.known);
  EXPECT_FALSE(rig.bias.from_stored);
  EXPECT_EQ(rig.bias.still_periods, 1);
  EXPECT_NEAR(rig.bias.bias.x, 0.01, 1e-3);
  EXPECT_NEAR(rig.bias.bias.y, -0.02, 1e-3);
  EXPECT_NEAR(rig.bias.bias.z, 0.005, 1e-3);
  // Still from ≈ 1.4 s (variance settling + 0.8 s) to 5 s.
  EXPECT_GT(rig.bias.still_time_s, 2.0);
  EXPECT_LT(rig.bias.still_time_s, 4.2);
  EXPECT_NEAR(rig.bias.still_time_s, (rig.still_samples - 1) * 0.01, 1e-6);
}

TEST(GyroBias, MovingPeriodDoesNotChangeIt) {
  Rig rig;
  rig.run(0, 5, false);
  rig.run(5, 5.5, true);
  ASSERT_TRUE(rig.bias.known);
  const Vec3 b = rig.bias.bias;
  rig.run(5.5, 20, true);
  EXPECT_EQ(rig.bias.bias, b);
  EXPECT_EQ(rig.bias.still_periods, 1);
}

TEST(GyroBias, ShortStillPeriodIsIgnored) {
  // Still from ≈ 1.4 s to 3 s: 1.6 s < min_still_s.
  Rig rig;
  rig.run(0, 3, false);
  rig.run(3, 5, true);
  EXPECT_FALSE(rig.bias.known);
  EXPECT_EQ(rig.bias.still_periods, 0);
  EXPECT_EQ(rig.bias.bias, Vec3{});
}

TEST(GyroBias, LongStillPeriodClosesWithoutMoving) {
  // A session that ends standing still: the period closes after 4·min_still_s = 8 s.
  Rig rig;
  rig.run(0, 12, false);
  ASSERT_TRUE(rig.bias.known);
  EXPECT_NEAR(rig.bias.bias.y, -0.02, 1e-3);
}

TEST(GyroBias, LaterPeriodsAreBlendedWithTheRunningEstimate) {
  // Noiseless periods of 3 s at b1 then b2, 7 s apart: alike in length, so alike in weight,
  // the second a little more for the bias's wander in between: k = (r + q·10) / (2r + q·10),
  // r = (sway / 3 s)², q = wander².
  GyroBias g;
  const Vec3 b1{0.01, 0.02, 0.03}, b2{0.03, 0.0, -0.01};
  for (int i = 0; i <= 300; ++i) g.update(i * 0.01, b1, true);
  g.update(3.01, {1, 1, 1}, false);
  ASSERT_TRUE(g.known);
  EXPECT_NEAR(g.bias.x, 0.01, 1e-15);
  for (int i = 0; i <= 300; ++i) g.update(10 + i * 0.01, b2, true);
  g.update(13.01, {1, 1, 1}, false);
  EXPECT_EQ(g.still_periods, 2);
  const double r = std::pow(g.settings.sway_rad / 3.0, 2);
  const double q = std::pow(g.settings.bias_walk_rad_s_sqrt_s, 2) * 10.0;
  const double k = (r + q) / (2 * r + q);
  EXPECT_GT(k, 0.5);
  EXPECT_LT(k, 0.51);
  EXPECT_NEAR(g.bias.x, 0.01 + k * 0.02, 1e-9);
  EXPECT_NEAR(g.bias.y, 0.02 - k * 0.02, 1e-9);
  EXPECT_NEAR(g.bias.z, 0.03 - k * 0.04, 1e-9);
  EXPECT_NEAR(g.still_time_s, 6.0, 1e-9);
}

TEST(GyroBias, AShortPeriodMovesALongOnesEstimateLittle) {
  // 8 s still (the sway averages out over it), then 2.5 s: the short period's mean has 3.2
  // times the σ per axis (10 times the variance), so it moves the estimate by
  // k = r₈ / (r₈ + r₂.₅) ≈ 9 %.
  GyroBias g;
  const Vec3 b1{0.01, 0.0, 0.0}, b2{0.02, 0.0, 0.0};
  for (int i = 0; i <= 800; ++i) g.update(i * 0.01, b1, true);
  g.update(8.01, {1, 1, 1}, false);
  for (int i = 0; i <= 250; ++i) g.update(20 + i * 0.01, b2, true);
  g.update(22.51, {1, 1, 1}, false);
  ASSERT_EQ(g.still_periods, 2);
  const double r8 = std::pow(g.settings.sway_rad / 8.0, 2);
  const double r2 = std::pow(g.settings.sway_rad / 2.5, 2);
  const double var = r8 + std::pow(g.settings.bias_walk_rad_s_sqrt_s, 2) * (22.5 - 8.0);
  const double k = var / (var + r2);
  EXPECT_GT(k, 0.08);
  EXPECT_LT(k, 0.10);
  EXPECT_NEAR(g.bias.x, 0.01 + k * 0.01, 1e-9);
}

TEST(GyroBias, StoredBiasIsReportedAsStoredUntilAStillPeriodReplacesIt) {
  Rig rig;
  rig.bias.set_stored({0.1, 0.2, 0.3});
  EXPECT_TRUE(rig.bias.known);
  EXPECT_TRUE(rig.bias.from_stored);
  EXPECT_EQ(rig.bias.bias, (Vec3{0.1, 0.2, 0.3}));
  rig.run(0, 4, true);  // walking does not touch it
  EXPECT_TRUE(rig.bias.from_stored);
  EXPECT_EQ(rig.bias.bias, (Vec3{0.1, 0.2, 0.3}));
  EXPECT_EQ(rig.bias.still_periods, 0);
  // A still period replaces the stored value outright (not blended with it).
  rig.run(4, 14, false);  // the walk's variance takes a few seconds to fade
  rig.run(14, 15, true);
  EXPECT_FALSE(rig.bias.from_stored);
  EXPECT_NEAR(rig.bias.bias.x, 0.01, 1e-3);
  EXPECT_NEAR(rig.bias.bias.z, 0.005, 1e-3);
}

}  // namespace
}  // namespace traverse::engine
