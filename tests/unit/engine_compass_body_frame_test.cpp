#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/body_frame.hpp"

namespace traverse::engine {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kG = 9.81;

void expect_vec(Vec3 expected, Vec3 actual, double tol = 1e-12) {
  EXPECT_NEAR(expected.x, actual.x, tol);
  EXPECT_NEAR(expected.y, actual.y, tol);
  EXPECT_NEAR(expected.z, actual.z, tol);
}

TEST(BodyFrame, PhoneFlatInHandForwardUpTheScreen) {
  // Screen up: the accelerometer reads +g along device +z, so down is −z.
  const BodyFrame f = BodyFrame::from_forward_axis("+y", {0, 0, kG});
  expect_vec({0, 1, 0}, f.x_axis);
  expect_vec({0, 0, -1}, f.z_axis);
  expect_vec({1, 0, 0}, f.y_axis);  // z × x = (−z) × y = x: device right is body right
  expect_vec({2, 1, -3}, f.to_body({1, 2, 3}));
}

TEST(BodyFrame, PhoneUprightOnBeltScreenTowardsWalker) {
  // Upright: +g along device +y, so down is −y; forward is −z (the back of the phone).
  const BodyFrame f = BodyFrame::from_forward_axis("-z", {0, kG, 0});
  expect_vec({0, 0, -1}, f.x_axis);
  expect_vec({0, -1, 0}, f.z_axis);
  expect_vec({1, 0, 0}, f.y_axis);  // (−y) × (−z) = y × z = x
  // At rest the body frame sees gravity along +z (down): f_body = (0, 0, −g).
  expect_vec({0, 0, -kG}, f.to_body({0, kG, 0}));
}

TEST(BodyFrame, TiltedDeviceStillPicksTheNearestDownAxis) {
  // Forward +x, device tilted 30° so that −y is the most downward of ±y, ±z.
  const Vec3 up{0, std::cos(30 * kDeg) * kG, std::sin(30 * kDeg) * kG};
  const BodyFrame f = BodyFrame::from_forward_axis("+x", up);
  expect_vec({0, -1, 0}, f.z_axis);
  expect_vec(cross(f.z_axis, f.x_axis), f.y_axis);
  EXPECT_DOUBLE_EQ(1.0, dot(cross(f.x_axis, f.y_axis), f.z_axis));  // right-handed
}

TEST(BodyFrame, RejectsBadAxesAndGravity) {
  EXPECT_THROW(BodyFrame::from_forward_axis("y", {0, 0, kG}), std::invalid_argument);
  EXPECT_THROW(BodyFrame::from_forward_axis("+w", {0, 0, kG}), std::invalid_argument);
  EXPECT_THROW(BodyFrame::from_forward_axis("", {0, 0, kG}), std::invalid_argument);
  EXPECT_THROW(BodyFrame::from_forward_axis("+y", {0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(BodyFrame::from_forward_axis("+y", {0, NAN, kG}), std::invalid_argument);
  // Forward pointing straight down: which axis is "down" is undetermined.
  EXPECT_THROW(BodyFrame::from_forward_axis("+y", {0.1, kG, 0}), std::invalid_argument);
  try {
    BodyFrame::from_forward_axis("forward", {0, 0, kG});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"forward\""), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("+x, -x"), std::string::npos) << e.what();
  }
}

TEST(Attitude, LevelUnit) {
  const Attitude a = attitude_from_gravity({0, 0, -kG});
  EXPECT_NEAR(0, a.pitch, 1e-15);
  EXPECT_NEAR(0, a.roll, 1e-15);
}

TEST(Attitude, HandComputedPitchAndRoll) {
  // Nose up 30°: f = g·(sin30°, 0, −cos30°) = (4.905, 0, −8.4957).
  Attitude a = attitude_from_gravity({4.905, 0, -8.495709211});
  EXPECT_NEAR(30 * kDeg, a.pitch, 1e-9);
  EXPECT_NEAR(0, a.roll, 1e-12);
  // Right side down 20°: f = g·(0, −sin20°, −cos20°) = (0, −3.3552, −9.2184).
  a = attitude_from_gravity({0, -3.355218, -9.218376});
  EXPECT_NEAR(0, a.pitch, 1e-12);
  EXPECT_NEAR(20 * kDeg, a.roll, 1e-6);
}

TEST(Attitude, RecoversAnyRotationOfGravity) {
  // Body-to-level rotation Ry(ϕ)·Rx(θ); the body sees f_body = (Ry·Rx)ᵀ·(0, 0, −g).
  for (double pitch = -80; pitch <= 80; pitch += 20) {
    for (double roll = -170; roll <= 170; roll += 34) {
      const Eigen::Matrix3d r = (Eigen::AngleAxisd(pitch * kDeg, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(roll * kDeg, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      const Eigen::Vector3d f = r.transpose() * Eigen::Vector3d(0, 0, -kG);
      const Attitude a = attitude_from_gravity({f.x(), f.y(), f.z()});
      EXPECT_NEAR(pitch * kDeg, a.pitch, 1e-12) << pitch << " " << roll;
      EXPECT_NEAR(roll * kDeg, a.roll, 1e-12) << pitch << " " << roll;
    }
  }
}

}  // namespace
}  // namespace traverse::engine
