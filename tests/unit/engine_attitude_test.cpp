#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/attitude.hpp"

namespace traverse::engine {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kG = 9.80665;

double angle_between(Vec3 a, Vec3 b) {
  return std::atan2(norm(cross(a, b)), dot(a, b));
}

TEST(GravityEstimate, FirstAccelerometerSampleInitialisesUp) {
  GravityEstimate g;
  EXPECT_FALSE(g.initialised);
  g.update_accel(0.0, {0, 3, 4});
  EXPECT_TRUE(g.initialised);
  EXPECT_NEAR(g.up.x, 0.0, 1e-15);
  EXPECT_NEAR(g.up.y, 0.6, 1e-15);
  EXPECT_NEAR(g.up.z, 0.8, 1e-15);
}

TEST(GravityEstimate, ZeroSpecificForceIsIgnored) {
  GravityEstimate g;
  g.update_accel(0.0, {0, 0, 0});
  EXPECT_FALSE(g.initialised);
  g.update_accel(0.01, {0, 0, kG});
  g.update_accel(0.02, {0, 0, 0});  // free fall says nothing about the vertical
  EXPECT_NEAR(g.up.z, 1.0, 1e-15);
}

TEST(GravityEstimate, StaticTiltConverges) {
  // Starts level, then the device is tilted and held: up converges to the normalised f.
  const Vec3 f = kG * Vec3{0.3, -0.2, 0.9327379} / norm(Vec3{0.3, -0.2, 0.9327379});
  const Vec3 expected = f / norm(f);
  GravityEstimate g;
  g.update_accel(0.0, {0, 0, kG});
  double after_half_second = 0;
  for (int i = 1; i <= 500; ++i) {
    g.update_accel(i * 0.01, f);
    if (i == 50) after_half_second = angle_between(g.up, expected);
  }
  // Accelerometer alone: τ = 0.6 s, so after 0.5 s part of the 21° is still to go.
  EXPECT_GT(after_half_second, 5 * kDeg);
  EXPECT_LT(angle_between(g.up, expected), 0.02 * kDeg);
  EXPECT_NEAR(norm(g.up), 1.0, 1e-12);
}

TEST(GravityEstimate, SamplesFarFromGravityPullLess) {
  // Same direction, |f| = g versus |f| = g + 6: the gate (3 m/s²) divides the gain by 1 + 2² = 5.
  const Vec3 dir = Vec3{0, 0.5, 1} / norm(Vec3{0, 0.5, 1});
  auto one_step = [&](double magnitude) {
    GravityEstimate g;
    g.update_accel(0.0, {0, 0, kG});
    g.update_accel(0.01, magnitude * dir);
    return angle_between(g.up, Vec3{0, 0, 1});
  };
  const double near_g = one_step(kG), far = one_step(kG + 6.0);
  EXPECT_GT(near_g, 0.0);
  EXPECT_NEAR(near_g / far, 5.0, 0.05);
}

// The device turns about its x axis at ω; in its frame the world's up vector is
// u(t) = (0, sin ωt, cos ωt), and an accelerometer at rest in that attitude reads g·u(t).
struct Tumble {
  double omega = 0.5;
  Vec3 up_at(double t) const { return {0, std::sin(omega * t), std::cos(omega * t)}; }
};

TEST(GravityEstimate, GyroscopeCarriesTheUpVectorThroughARotation) {
  const Tumble tumble;
  GravityEstimate g;
  double worst = 0;
  for (int i = 0; i <= 300; ++i) {
    const double t = i * 0.01;
    g.update_gyro(t, {tumble.omega, 0, 0});
    g.update_accel(t, kG * tumble.up_at(t));
    worst = std::max(worst, angle_between(g.up, tumble.up_at(t)));
  }
  EXPECT_LT(worst, 2 * kDeg);
  EXPECT_GT(g.up.y, 0.99);  // 1.5 rad ≈ 86° turned: up is now almost +y
}

TEST(GravityEstimate, GyroscopeAloneFollowsTheRotation) {
  // With no accelerometer pull at all (only the first sample) the integration alone must follow:
  // this checks the sign of du/dt = −ω × u.
  const Tumble tumble;
  GravityEstimate g;
  g.update_gyro(0.0, {tumble.omega, 0, 0});
  g.update_accel(0.0, kG * tumble.up_at(0));
  for (int i = 1; i <= 200; ++i) g.update_gyro(i * 0.01, {tumble.omega, 0, 0});
  EXPECT_LT(angle_between(g.up, tumble.up_at(2.0)), 0.1 * kDeg);
}

TEST(GravityEstimate, WithoutGyroscopeTheLowPassLags) {
  // The same rotation from the accelerometer alone lags by about ω·τ = 0.5 · 0.6 rad = 17°:
  // the gyroscope is what keeps the previous test under 2°.
  const Tumble tumble;
  GravityEstimate g;
  double worst = 0;
  for (int i = 0; i <= 300; ++i) {
    const double t = i * 0.01;
    g.update_accel(t, kG * tumble.up_at(t));
    worst = std::max(worst, angle_between(g.up, tumble.up_at(t)));
  }
  EXPECT_GT(worst, 10 * kDeg);
}

TEST(GravityEstimate, GyroscopeRidesThroughWalkingAccelerations) {
  // Level and still in attitude, but the accelerometer sees ±3 m/s² of sideways and vertical
  // body acceleration at the step rhythm; once the first sample's tilt has been pulled out, the
  // estimate must stay within 2° of vertical.
  GravityEstimate g;
  double worst = 0;
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * 0.01;
    const double ph = 2 * kPi * 1.8 * t;
    g.update_gyro(t, {0, 0, 0});
    g.update_accel(t, {1.5 * std::sin(ph / 2), 1.0 * std::cos(ph), kG + 2.5 * std::sin(ph)});
    if (t > 6.0) worst = std::max(worst, angle_between(g.up, {0, 0, 1}));
  }
  EXPECT_LT(worst, 2 * kDeg);
}

TEST(GravityEstimate, LongGyroscopeGapIsNotIntegrated) {
  GravityEstimate g;
  g.update_gyro(0.0, {1, 0, 0});
  g.update_accel(0.0, {0, 0, kG});
  g.update_gyro(2.0, {1, 0, 0});  // 2 s > 0.5 s: restart rather than turn by 2 rad
  EXPECT_NEAR(g.up.z, 1.0, 1e-15);
}

}  // namespace
}  // namespace traverse::engine
