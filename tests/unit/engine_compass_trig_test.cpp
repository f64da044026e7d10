// The trigonometric form of the attitude (used per magnetometer sample) agrees with the angles.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/body_frame.hpp"
#include "engine/compass.hpp"

namespace traverse::engine {
namespace {

TEST(AttitudeTrig, MatchesTheAnglesAndEquationOne) {
  const Vec3 b{21.0, -4.0, 40.0};
  for (double pitch = -1.2; pitch <= 1.2; pitch += 0.3) {
    for (double roll = -3.0; roll <= 3.0; roll += 0.5) {
      // The specific force of a unit at rest with this attitude, scaled anyhow.
      const Vec3 f = 3.7 * Vec3{std::sin(pitch), -std::cos(pitch) * std::sin(roll),
                                -std::cos(pitch) * std::cos(roll)};
      const Attitude a = attitude_from_gravity(f);
      const AttitudeTrig t = attitude_trig_from_gravity(f);
      EXPECT_NEAR(t.angles().pitch, a.pitch, 1e-12);
      EXPECT_NEAR(t.angles().roll, a.roll, 1e-12);
      EXPECT_NEAR(t.sin_pitch, std::sin(pitch), 1e-12);
      EXPECT_NEAR(t.cos_roll, std::cos(roll), 1e-12);
      const Vec3 l1 = level(b, a), l2 = level(b, t);
      EXPECT_NEAR(l1.x, l2.x, 1e-9);
      EXPECT_NEAR(l1.y, l2.y, 1e-9);
      EXPECT_NEAR(l1.z, l2.z, 1e-9);
      const HorizontalField h = tilt_compensate(b, a);
      EXPECT_NEAR(horizontal_of(l2).x, h.x, 1e-9);
      EXPECT_NEAR(dip_of(l2), magnetic_dip(b, a), 1e-12);
    }
  }
}

}  // namespace
}  // namespace traverse::engine
