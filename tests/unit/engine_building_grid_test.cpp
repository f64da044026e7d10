#include "engine/building_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

TEST(BuildingGrid, SnapsToTheNearestOfTheFourDirections) {
  traverse::engine::BuildingGrid g;
  EXPECT_FALSE(g.snap(10 * kDeg));  // no grid, nothing to snap to
  g.set_azimuth(249.5 * kDeg);      // the same walls as 69.5°
  EXPECT_NEAR(g.azimuth_rad / kDeg, 69.5, 1e-12);
  EXPECT_NEAR(*g.snap(75 * kDeg) / kDeg, 69.5, 1e-9);
  EXPECT_NEAR(std::remainder(*g.snap(150 * kDeg) / kDeg - 159.5, 360), 0, 1e-9);
  EXPECT_NEAR(std::remainder(*g.snap(-15 * kDeg) / kDeg + 20.5, 360), 0, 1e-9);
  EXPECT_NEAR(std::remainder(*g.snap(355 * kDeg) / kDeg - 339.5, 360), 0, 1e-9);
  // Beyond the capture angle (20°) the walk is not along the walls.
  EXPECT_FALSE(g.snap(114.6 * kDeg));
  EXPECT_TRUE(g.snap(89.4 * kDeg));
  g.set_azimuth(-20 * kDeg);
  EXPECT_NEAR(g.azimuth_rad / kDeg, 70, 1e-12);
}

TEST(StraightWalk, NeedsTheLastStepsWithinTheTolerance) {
  traverse::engine::StraightWalk w;
  const double tol = 4 * kDeg;
  // The body swings 3° to either side at alternate steps: still straight.
  const double swing[] = {3 * kDeg, -3 * kDeg};
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(w.update(swing[i % 2], 3, tol)) << i;  // too few
  EXPECT_TRUE(w.update(swing[0], 3, tol));
  EXPECT_TRUE(w.update(swing[1], 3, tol));
  // A turn of 10°: not straight until three strides on the new course.
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(w.update(10 * kDeg + swing[i % 2], 3, tol)) << i;
  EXPECT_TRUE(w.update(10 * kDeg + swing[0], 3, tol));
}
