#include "engine/wall_evidence.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace {

// Legs of `n` steps of 0.7 m at each azimuth, with a ±1° sway at alternate steps.
std::vector<traverse::engine::Step> legs(const std::vector<double>& azimuths_deg, int n) {
  std::vector<traverse::engine::Step> steps;
  for (double a : azimuths_deg)
    for (int i = 0; i < n; ++i) {
      traverse::engine::Step s;
      s.index = static_cast<int>(steps.size());
      s.azimuth_deg = a + (i % 2 ? 1.0 : -1.0);
      s.length_m = 0.7;
      steps.push_back(s);
    }
  return steps;
}

}  // namespace

TEST(WallEvidence, StraightLegsAlongTheFourWallsGiveOneAzimuth) {
  // A block walked round: 70°, 160°, 250°, 340° are all the walls at 70°.
  const auto ev = traverse::engine::wall_evidence(legs({70, 160, 250, 340}, 20));
  EXPECT_NEAR(ev.azimuth_deg(), 70.0, 0.05);
  EXPECT_GT(ev.concentration(), 0.99);
  // Only the steps with 3 straight steps on either side count: 14 of each 20, 0.7 m each.
  EXPECT_NEAR(ev.straight_m, 4 * 14 * 0.7, 1e-9);
  EXPECT_EQ(ev.sessions, 1);
}

TEST(WallEvidence, TurnsAndTurningOnTheSpotAddNothing) {
  auto steps = legs({70, 115}, 20);  // the second leg at 45° to the walls
  for (int i = 20; i < 40; ++i) steps[i].motion = traverse::engine::MotionType::turning;
  const auto ev = traverse::engine::wall_evidence(steps);
  EXPECT_NEAR(ev.straight_m, 14 * 0.7, 1e-9);  // the first leg only
  EXPECT_NEAR(ev.azimuth_deg(), 70.0, 0.05);
}

TEST(WallEvidence, WalksThatDisagreeWeighLessThanTheirLength) {
  // Two walks along 70°-walls, one whose compass saw them at 85°: the pooled vector is the
  // sum, the 15° apart reduce its concentration (cos 60° for the pair at 4α).
  auto a = traverse::engine::wall_evidence(legs({70, 160}, 20));
  const auto b = traverse::engine::wall_evidence(legs({85, 175}, 20));
  a.merge(b);
  EXPECT_EQ(a.sessions, 2);
  EXPECT_NEAR(a.azimuth_deg(), 77.5, 0.1);
  EXPECT_NEAR(a.concentration(), std::cos(30.0 * std::numbers::pi / 180), 0.01);
}

TEST(WallEvidence, AGridIsLearntOnlyFromEnoughAgreeingWalks) {
  const auto one = traverse::engine::wall_evidence(legs({70, 160, 250, 340}, 20));  // 39 m straight
  traverse::engine::WallEvidence pooled;
  for (int i = 0; i < 2; ++i) pooled.merge(one);
  EXPECT_FALSE(traverse::engine::learnt_grid_azimuth_deg(pooled));  // two walks
  pooled.merge(one);
  EXPECT_FALSE(traverse::engine::learnt_grid_azimuth_deg(pooled));  // 118 m, under 150 m
  pooled.merge(one);
  ASSERT_TRUE(traverse::engine::learnt_grid_azimuth_deg(pooled));
  EXPECT_NEAR(*traverse::engine::learnt_grid_azimuth_deg(pooled), 70.0, 0.05);
  // Walks along walls 45° apart cancel: no grid, however many.
  const auto diagonal = traverse::engine::wall_evidence(legs({115, 205, 295, 25}, 20));
  for (int i = 0; i < 4; ++i) pooled.merge(diagonal);
  EXPECT_LT(pooled.concentration(), 0.01);
  EXPECT_FALSE(traverse::engine::learnt_grid_azimuth_deg(pooled));
}
