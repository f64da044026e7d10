#include "engine/motion_gate.hpp"

#include <gtest/gtest.h>

namespace {
using traverse::engine::MotionGate;
using traverse::engine::MotionType;
using traverse::engine::VerticalEvidence;
}  // namespace

TEST(MotionGate, ForwardStepsSetTheWalkingAcceleration) {
  MotionGate g;
  EXPECT_EQ(g.update(MotionType::forward, 0.1, 1.5), MotionType::forward);
  EXPECT_DOUBLE_EQ(g.walking_rms, 1.5);
  EXPECT_EQ(g.update(MotionType::forward, 0.1, 3.5), MotionType::forward);
  EXPECT_DOUBLE_EQ(g.walking_rms, 1.5 + 2.0 / 20);
}

TEST(MotionGate, SmallMarginsAndHandlingAreForward) {
  MotionGate g;
  // Before any forward step there is nothing to compare with.
  EXPECT_EQ(g.update(MotionType::backward, 0.3, 1.0), MotionType::forward);
  g.walking_rms = 1.5;
  EXPECT_EQ(g.update(MotionType::backward, 0.05, 1.2), MotionType::forward);  // small margin
  EXPECT_EQ(g.update(MotionType::side_left, 0.2, 6.0), MotionType::forward);  // phone waved
  EXPECT_EQ(g.update(MotionType::side_left, 0.2, 1.2), MotionType::side_left);
  EXPECT_EQ(g.update(MotionType::backward, 0.08, 2.4), MotionType::backward);  // at both limits
}

TEST(MotionGate, TurningOnTheSpotIsAQuietStep) {
  MotionGate g;
  g.walking_rms = 1.8;
  EXPECT_EQ(g.update(MotionType::turning, 0.01, 0.55), MotionType::turning);
  EXPECT_EQ(g.update(MotionType::turning, 0.30, 1.50), MotionType::forward);  // a corner in stride
  EXPECT_EQ(g.update(MotionType::standing, 0.0, 0.1), MotionType::standing);
}

TEST(MotionGate, TheBarometerDecidesStairs) {
  MotionGate g;
  g.walking_rms = 1.5;
  const VerticalEvidence level{false, 0.0, 0.01};
  EXPECT_EQ(g.update(MotionType::stairs_up, 0.3, 1.6, level), MotionType::forward);
  const VerticalEvidence climbing{false, 0.0, 0.2};  // the model not yet on stairs
  EXPECT_EQ(g.update(MotionType::stairs_up, 0.01, 1.6, climbing), MotionType::stairs_up);
  EXPECT_EQ(g.update(MotionType::stairs_down, 0.3, 1.6, climbing), MotionType::forward);
  const VerticalEvidence flight{true, -0.17, -0.25};
  EXPECT_EQ(g.update(MotionType::forward, 0.2, 1.6, flight), MotionType::stairs_down);
  EXPECT_EQ(g.update(MotionType::side_left, 0.2, 1.6, flight), MotionType::stairs_down);
  // Without a barometer, the classifier's stairs need the margin.
  EXPECT_EQ(g.update(MotionType::stairs_up, 0.05, 1.6), MotionType::forward);
  EXPECT_EQ(g.update(MotionType::stairs_up, 0.1, 1.6), MotionType::stairs_up);
}
