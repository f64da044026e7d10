#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

#include "engine/body_frame.hpp"
#include "engine/compass.hpp"

namespace traverse::engine {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The field a unit at azimuth ψ, pitch ϕ and roll θ measures, built with Eigen's rotations
// rather than the formulas under test: magnetic NED field H·(1, 0, tanδ) seen through
// (Rz(ψ)·Ry(ϕ)·Rx(θ))ᵀ.
Vec3 body_field(double azimuth, Attitude a, double horizontal, double dip) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(azimuth, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(a.pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(a.roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d b =
      r.transpose() * Eigen::Vector3d(horizontal, 0, horizontal * std::tan(dip));
  return {b.x(), b.y(), b.z()};
}

double wrap_pi(double a) {
  return std::remainder(a, 2 * kPi);
}

TEST(TiltCompensate, HandComputedEquation1) {
  // ϕ = 10°, θ = −20°, b = (20, −5, 40) µT:
  // Hx = 20·cos10° + (−5)·sin(−20°)·sin10° + 40·cos(−20°)·sin10°
  //    = 19.696155 + 0.296955 + 6.527037 = 26.520147
  // Hy = (−5)·cos(−20°) − 40·sin(−20°) = −4.698463 + 13.680806 = 8.982343
  // α = atan2(−8.982343, 26.520147) = −18.7112° → 341.2888°
  const HorizontalField h = tilt_compensate({20, -5, 40}, {10 * kDeg, -20 * kDeg});
  EXPECT_NEAR(26.520147, h.x, 1e-6);
  EXPECT_NEAR(8.982343, h.y, 1e-6);
  EXPECT_NEAR(341.2888, magnetic_azimuth(h) / kDeg, 1e-4);
}

TEST(TiltCompensate, UndoesAnyAttitude) {
  for (double pitch = -60; pitch <= 60; pitch += 15) {
    for (double roll = -150; roll <= 150; roll += 25) {
      for (double azimuth = 0; azimuth < 360; azimuth += 37) {
        const Attitude a{pitch * kDeg, roll * kDeg};
        const Vec3 b = body_field(azimuth * kDeg, a, 20.0, 64 * kDeg);
        const HorizontalField h = tilt_compensate(b, a);
        EXPECT_NEAR(20.0 * std::cos(azimuth * kDeg), h.x, 1e-9);
        EXPECT_NEAR(-20.0 * std::sin(azimuth * kDeg), h.y, 1e-9);
        EXPECT_NEAR(0, wrap_pi(magnetic_azimuth(h) - azimuth * kDeg), 1e-9);
        EXPECT_NEAR(64 * kDeg, magnetic_dip(b, a), 1e-9);
      }
    }
  }
}

TEST(MagneticAzimuth, QuadrantsAndRange) {
  EXPECT_DOUBLE_EQ(0, magnetic_azimuth({20, 0}));           // facing magnetic north
  EXPECT_NEAR(kPi / 2, magnetic_azimuth({0, -20}), 1e-15);  // east: field on the left (−y)
  EXPECT_NEAR(kPi, magnetic_azimuth({-20, 0}), 1e-15);
  EXPECT_NEAR(3 * kPi / 2, magnetic_azimuth({0, 20}), 1e-15);
  EXPECT_NEAR(7 * kPi / 4, magnetic_azimuth({1, 1}), 1e-15);  // 315°, never negative
  for (double a = -3; a < 10; a += 0.1) {
    const double alpha = magnetic_azimuth({std::cos(a), -std::sin(a)});
    EXPECT_GE(alpha, 0);
    EXPECT_LT(alpha, 2 * kPi);
  }
}

TEST(AzimuthError, HandComputedEquation4) {
  // δ = 60° (tanδ = 1.7320508), α = 30°, Δθ = 1°, Δϕ = 2°, level:
  // Δα = tanδ·(Δθ·cosα − Δϕ·sinα) = 1.7320508·(0.01745329·0.8660254 − 0.03490659·0.5)
  //    = 1.7320508·(0.01511499 − 0.01745329) = −0.00405005 rad
  EXPECT_NEAR(-0.00405005, azimuth_error(1 * kDeg, 2 * kDeg, 30 * kDeg, 60 * kDeg), 1e-8);
  // Pitched 10°: the roll term becomes Δθ·(sinϕ + cosϕ·tanδ·cosα):
  // 0.01745329·(0.17364818 + 0.98480775·1.5) − 0.03490659·0.8660254 = −0.00141705 rad
  EXPECT_NEAR(-0.00141705, azimuth_error(1 * kDeg, 2 * kDeg, 30 * kDeg, 60 * kDeg, 10 * kDeg),
              1e-8);
  // σα = √((σθ·tanδ·cosα)² + (σϕ·tanδ·sinα)²) = √(0.02617994² + 0.03022998²) = 0.03999052 rad
  EXPECT_NEAR(0.03999052, azimuth_sigma(1 * kDeg, 2 * kDeg, 30 * kDeg, 60 * kDeg), 1e-8);
  // No dip, level: attitude errors do not move the azimuth.
  EXPECT_DOUBLE_EQ(0, azimuth_sigma(0.1, 0.1, 1.0, 0.0));
}

// Eq. 4 must be the true first-order error of Eq. 1 + Eq. 2, sign included: compensate a field
// measured at the true attitude with a slightly wrong one and compare.
TEST(AzimuthError, MatchesFiniteDifferencesOfEquations1And2) {
  const double step = 1e-5;
  for (double dip : {-50.0, 0.0, 30.0, 64.0, 75.0}) {
    for (double azimuth = 5; azimuth < 360; azimuth += 40) {
      for (double pitch : {-25.0, 0.0, 15.0}) {
        for (double roll : {-30.0, 0.0, 20.0}) {
          const Attitude truth{pitch * kDeg, roll * kDeg};
          const Vec3 b = body_field(azimuth * kDeg, truth, 20.0, dip * kDeg);
          const double alpha = magnetic_azimuth(tilt_compensate(b, truth));
          for (auto [d_roll, d_pitch] : {std::pair{step, 0.0}, {0.0, step}, {step, -step}}) {
            const Attitude wrong{truth.pitch + d_pitch, truth.roll + d_roll};
            const double measured = wrap_pi(magnetic_azimuth(tilt_compensate(b, wrong)) - alpha);
            const double predicted =
                azimuth_error(d_roll, d_pitch, azimuth * kDeg, dip * kDeg, pitch * kDeg);
            EXPECT_NEAR(predicted, measured, 2e-9)
                << "dip " << dip << " azimuth " << azimuth << " pitch " << pitch << " roll " << roll
                << " d_roll " << d_roll << " d_pitch " << d_pitch;
          }
        }
      }
    }
  }
}

TEST(AzimuthError, PrintedRollSignOfTheSeedIsNotTheDerivative) {
  // At α = 0, δ = 60°, level, a roll error Δθ moves the computed azimuth by +Δθ·tanδ; the
  // seed's −Δθ·tanδ·cosα would predict the opposite.
  const double d = 1e-5;
  const Attitude level{0, 0};
  const Vec3 b = body_field(0, level, 20.0, 60 * kDeg);
  const double moved = wrap_pi(magnetic_azimuth(tilt_compensate(b, {0, d})));
  EXPECT_GT(moved, 0);
  EXPECT_NEAR(d * std::tan(60 * kDeg), moved, 1e-10);
}

TEST(Compass, PhoneFlatInHandFacingNorthEast) {
  // Screen up, top (+y) 45° east of magnetic north, dip 64°, H = 20 µT. For this carrying
  // position body = (device y, device x, −device z), so the device reads (b.y, b.x, −b.z).
  const Vec3 b_body = body_field(45 * kDeg, {0, 0}, 20.0, 64 * kDeg);
  const Vec3 b_device{b_body.y, b_body.x, -b_body.z};
  const Vec3 f_device{0, 0, 9.81};
  const BodyFrame frame = BodyFrame::from_forward_axis("+y", f_device);
  const Attitude a = attitude_from_gravity(frame.to_body(f_device));
  EXPECT_NEAR(0, a.pitch, 1e-15);
  EXPECT_NEAR(0, a.roll, 1e-15);
  const double alpha = magnetic_azimuth(tilt_compensate(frame.to_body(b_device), a));
  EXPECT_NEAR(45.0, alpha / kDeg, 1e-9);
}

}  // namespace
}  // namespace traverse::engine
