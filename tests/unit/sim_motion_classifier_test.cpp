// The motion classifier (engine/motion_classifier.hpp) on simulated walks, through the real
// step detector: the labelled `motion-patterns` walk on seeds the dictionary was not learnt on
// (it was learnt on 101–106), and the forward walks of the other scenarios. These live with the
// simulator's tests because they need it (engine_tests links the engine alone); the engine-only
// tests are in engine_motion_classifier_test.cpp.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "tests/unit/sim_motion_walk.hpp"

namespace traverse::engine {
namespace {

using Confusion = std::array<std::array<int, kMotionTypes>, kMotionTypes>;  // [truth][decided]

struct Score {
  Confusion confusion{};
  int steps = 0, right = 0;
  double accuracy() const { return steps ? static_cast<double>(right) / steps : 0.0; }
};

Score score(const std::vector<testing::ClassifiedStep>& steps, Score s = {}) {
  for (const testing::ClassifiedStep& c : steps) {
    ++s.confusion[index_of(c.truth)][index_of(c.result.type)];
    ++s.steps;
    s.right += c.truth == c.result.type;
  }
  return s;
}

void print(const std::string& title, const Score& s) {
  std::printf("%s: %d of %d steps right (%.1f %%)\n%-11s", title.c_str(), s.right, s.steps,
              100 * s.accuracy(), "truth\\got");
  for (const MotionType m : kAllMotionTypes)
    std::printf(" %11s", std::string(to_string(m)).c_str());
  std::printf("\n");
  for (const MotionType t : kAllMotionTypes) {
    std::printf("%-11s", std::string(to_string(t)).c_str());
    for (const MotionType m : kAllMotionTypes)
      std::printf(" %11d", s.confusion[index_of(t)][index_of(m)]);
    std::printf("\n");
  }
}

sim::Simulation walk(const char* scenario, std::uint64_t seed, const char* placement,
                     double misalignment_deg = 0) {
  sim::ScenarioOptions o;
  o.seed = seed;
  o.placement = placement;
  o.misalignment_deg = misalignment_deg;
  return sim::simulate(scenario, o);
}

// The target: at least 95 % of the detected steps of every motion classified right.
TEST(SimMotionClassifier, MotionPatternsWalkIsClassified) {
  for (const char* placement : {"belt", "hand"}) {
    Score s;
    for (const std::uint64_t seed : {7, 8, 9})
      s = score(testing::classify_walk(walk("motion-patterns", seed, placement)), s);
    print(std::string("motion-patterns, ") + placement + ", seeds 7-9", s);
    EXPECT_GE(s.accuracy(), 0.95) << placement;
    // Every motion that steps was seen and mostly recognised.
    for (const MotionType m :
         {MotionType::forward, MotionType::backward, MotionType::side_left, MotionType::side_right,
          MotionType::stairs_up, MotionType::stairs_down}) {
      const auto& row = s.confusion[index_of(m)];
      int n = 0;
      for (const int k : row) n += k;
      EXPECT_GE(n, 20) << placement << " " << to_string(m);
      EXPECT_GE(row[index_of(m)], 0.9 * n) << placement << " " << to_string(m);
    }
  }
}

// Forward walks with corners (loop) and without (straight), either placement: the corners turn
// up to 30° a step but surge, so they are no turns on the spot.
TEST(SimMotionClassifier, ForwardWalksStayForward) {
  for (const char* scenario : {"loop", "straight"})
    for (const char* placement : {"belt", "hand"}) {
      const Score s = score(testing::classify_walk(walk(scenario, 3, placement)));
      const double forward =
          static_cast<double>(
              s.confusion[index_of(MotionType::forward)][index_of(MotionType::forward)]) /
          s.steps;
      std::printf("%s, %s: %d steps, %.1f %% forward\n", scenario, placement, s.steps,
                  100 * forward);
      EXPECT_GT(s.steps, 250) << scenario << " " << placement;
      EXPECT_GE(forward, 0.98) << scenario << " " << placement;
      if (forward < 0.98) print(std::string(scenario) + ", " + placement, s);
    }
}

// A misaligned phone: the caller turns the levelled forward axis by the misalignment, and the
// patterns are those of the aligned device.
TEST(SimMotionClassifier, MisalignedDeviceWithItsMisalignmentGiven) {
  const Score s = score(testing::classify_walk(walk("motion-patterns", 7, "hand", 25)));
  print("motion-patterns, hand misaligned 25 deg, seed 7", s);
  EXPECT_GE(s.accuracy(), 0.95);
  // The frame matters: told the device is aligned when it is 90° off, the classifier reads
  // forwards as sideways.
  const Score wrong =
      score(testing::classify_walk(walk("motion-patterns", 7, "hand", 90), {}, 0.0));
  EXPECT_LT(wrong.accuracy(), 0.7);
}

// Standing with the device handled three times: no steps, or steps that are standing.
TEST(SimMotionClassifier, StandingIsNoStepOrStanding) {
  for (const char* placement : {"belt", "hand"}) {
    const auto steps = testing::classify_walk(walk("standing", 3, placement));
    for (const testing::ClassifiedStep& c : steps)
      EXPECT_EQ(c.result.type, MotionType::standing) << placement << " at " << c.event.t;
  }
  // The same walk's 10 s standing, read as steps by a caller that asks anyway.
  const sim::Simulation sim = walk("motion-patterns", 7, "belt");
  MotionClassifier classifier;
  GravityEstimate gravity;
  const Session& s = sim.session;
  const auto body = BodyFrame::from_forward_axis(s.device.forward_axis, {0, 1, 0});
  const auto [from, to] = sim.truth.still[1];  // the 10 s after the stairs
  int asked = 0;
  for (std::size_t i = 0; i < s.accelerometer.size() && s.accelerometer.t[i] < to; ++i) {
    const Vec3 f{s.accelerometer.x[i], s.accelerometer.y[i], s.accelerometer.z[i]};
    const double t = s.accelerometer.t[i];
    gravity.update_accel(t, f);
    classifier.add_sample(t, f, gravity.up, *walking_forward(gravity.up, body.x_axis, 0));
    if (t > from + 1 && t - 0.55 > from && std::fmod(t - from, 0.55) < 0.01) {
      const MotionResult r = classifier.classify(t - 0.55, t);
      EXPECT_EQ(r.type, MotionType::standing) << t;
      EXPECT_FALSE(displaces(r.type));
      ++asked;
    }
  }
  EXPECT_GT(asked, 10);
}

}  // namespace
}  // namespace traverse::engine
