// The motion classifier's pieces on hand-made signals. The classifier on simulated walks through
// the real step detector is in sim_motion_classifier_test.cpp (it needs the simulator).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "engine/motion_classifier.hpp"
#include "engine/motion_dictionary.hpp"
#include "engine/motion_type.hpp"

namespace traverse::engine {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;

TEST(EngineMotionType, NamesOffsetsAndDisplacement) {
  const char* names[] = {"forward",   "backward",    "side_left", "side_right",
                         "stairs_up", "stairs_down", "turning",   "standing"};
  for (std::size_t k = 0; k < kMotionTypes; ++k) {
    EXPECT_EQ(to_string(kAllMotionTypes[k]), names[k]);
    EXPECT_EQ(index_of(kAllMotionTypes[k]), k);
    EXPECT_EQ(motion_type_from_string(names[k]), kAllMotionTypes[k]);
  }
  EXPECT_FALSE(motion_type_from_string("sideways"));
  EXPECT_DOUBLE_EQ(azimuth_offset_rad(MotionType::forward), 0);
  EXPECT_DOUBLE_EQ(azimuth_offset_rad(MotionType::backward), kPi);
  EXPECT_DOUBLE_EQ(azimuth_offset_rad(MotionType::side_left), -kPi / 2);
  EXPECT_DOUBLE_EQ(azimuth_offset_rad(MotionType::side_right), kPi / 2);
  EXPECT_DOUBLE_EQ(azimuth_offset_rad(MotionType::stairs_up), 0);
  EXPECT_DOUBLE_EQ(azimuth_offset_rad(MotionType::turning), 0);
  EXPECT_TRUE(displaces(MotionType::stairs_down));
  EXPECT_FALSE(displaces(MotionType::turning));
  EXPECT_FALSE(displaces(MotionType::standing));
}

TEST(EngineMotionClassifier, WalkingForwardLevelsAndTurnsClockwise) {
  const Vec3 up{0, 0, 1};
  const auto f = walking_forward(up, {0, 1, 0.5}, 0);  // raised forward axis
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->x, 0, 1e-12);
  EXPECT_NEAR(f->y, 1, 1e-12);
  EXPECT_NEAR(f->z, 0, 1e-12);
  // Seen from above (up = +z, forward = +y = north), clockwise by 90° is +x = east.
  const auto r = walking_forward(up, {0, 1, 0}, kPi / 2);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->x, 1, 1e-12);
  EXPECT_NEAR(r->y, 0, 1e-12);
  EXPECT_FALSE(walking_forward(up, {0.1, 0, 1}, 0));  // within 6° of vertical
}

// One step of 0.5 s at 200 Hz: up = g + A cos(2πu), forward = B sin(2πu), left = 0.
std::vector<WalkingFrameSample> sinusoid_step(double t0, double a, double b) {
  std::vector<WalkingFrameSample> s;
  for (int i = -5; i <= 105; ++i) {
    const double t = t0 + 0.005 * i, x = 2 * kPi * (t - t0) / 0.5;
    s.push_back({t, b * std::sin(x), 0.0, kG + a * std::cos(x)});
  }
  return s;
}

TEST(EngineMotionDictionary, PatternOfASinusoid) {
  const auto s = sinusoid_step(10, 2.0, 0.0);
  const auto p = step_pattern(s, 10, 10.5);
  ASSERT_TRUE(p);
  // 32 points of cos: Σcos² = 16, so the unit-norm shape is cos(2π(i+½)/32) / 4; the RMS of
  // A cos is A/√2. Linear interpolation of a 200 Hz sampled cosine errs by < 1e-3.
  EXPECT_NEAR(p->rms_mps2, 2.0 / std::sqrt(2.0), 2e-3);
  for (std::size_t i = 0; i < kPatternPoints; ++i) {
    EXPECT_NEAR(p->shape[i], 0, 1e-12);                   // forward
    EXPECT_NEAR(p->shape[kPatternPoints + i], 0, 1e-12);  // left
    EXPECT_NEAR(p->shape[2 * kPatternPoints + i],         // up: gravity removed
                std::cos(2 * kPi * (i + 0.5) / kPatternPoints) / 4, 1e-3);
  }
  // Not covered, a gap, a step too short.
  EXPECT_FALSE(step_pattern(s, 9.5, 10.5));
  EXPECT_FALSE(step_pattern(s, 10, 11.0));
  std::vector<WalkingFrameSample> gap = s;
  gap.erase(gap.begin() + 30, gap.begin() + 60);  // 0.15 s missing out of 0.5
  EXPECT_FALSE(step_pattern(gap, 10, 10.5));
  EXPECT_FALSE(step_pattern(s, 10, 10.1));
}

std::array<float, kPatternSize> as_template(const PatternShape& p) {
  std::array<float, kPatternSize> t{};
  for (std::size_t i = 0; i < kPatternSize; ++i) t[i] = static_cast<float>(p[i]);
  return t;
}

TEST(EngineMotionDictionary, CorrelationAllowsSmallShifts) {
  const PatternShape p = step_pattern(sinusoid_step(0, 2.0, 1.0), 0, 0.5)->shape;
  PatternShape shifted{};  // every axis one point later
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t i = 0; i < kPatternPoints; ++i)
      shifted[a * kPatternPoints + (i + 1) % kPatternPoints] = p[a * kPatternPoints + i];
  const auto t = as_template(p);
  EXPECT_NEAR(shape_correlation(t, p, 0), 1.0, 1e-6);
  // A shift of one point of 32 on a pure harmonic: cos(2π/32).
  EXPECT_NEAR(shape_correlation(t, shifted, 0), std::cos(2 * kPi / 32), 1e-6);
  EXPECT_NEAR(shape_correlation(t, shifted, 1), 1.0, 1e-6);
  PatternShape opposite{};
  for (std::size_t i = 0; i < kPatternSize; ++i) opposite[i] = -p[i];
  EXPECT_NEAR(shape_correlation(t, opposite, 0), -1.0, 1e-6);
}

TEST(EngineMotionDictionary, LearnerAveragesAlignedPatterns) {
  const StepPattern fwd = *step_pattern(sinusoid_step(0, 2.0, 1.0), 0, 0.5);
  const StepPattern back = *step_pattern(sinusoid_step(0, 2.0, -1.0), 0, 0.5);
  StepPattern late = fwd;  // the same step timed one point late
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t i = 0; i < kPatternPoints; ++i)
      late.shape[a * kPatternPoints + (i + 1) % kPatternPoints] = fwd.shape[a * kPatternPoints + i];
  MotionDictionaryLearner learner(2, 3);
  for (int k = 0; k < 4; ++k) learner.add(MotionType::forward, k % 2 ? late : fwd);
  learner.add(MotionType::backward, back);  // too few: no template
  learner.add(MotionType::backward, back);
  learner.add(MotionType::forward, StepPattern{});  // no acceleration: nothing to learn
  EXPECT_EQ(learner.count(MotionType::forward), 4u);
  EXPECT_EQ(learner.count(MotionType::backward), 2u);
  const auto t = learner.templates();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].type, MotionType::forward);
  // Aligned before averaging: the template is the pattern itself (at one of its two timings).
  const double c = std::max(shape_correlation(t[0].shape, fwd.shape, 0),
                            shape_correlation(t[0].shape, late.shape, 0));
  EXPECT_NEAR(c, 1.0, 1e-6);
}

// A dictionary of four hand-made templates: forward (surge −sin against the vertical cos),
// backward (surge reversed), turning (vertical only), stairs up (vertical only, second harmonic).
struct HandMade {
  std::vector<MotionTemplate> templates;
  HandMade() {
    auto make = [](MotionType m, double surge, double second) {
      std::vector<WalkingFrameSample> s;
      for (int i = -5; i <= 105; ++i) {
        const double t = 0.005 * i, x = 2 * kPi * t / 0.5;
        s.push_back({t, -surge * std::sin(x), 0.0, kG + std::cos(x) + second * std::cos(2 * x)});
      }
      return MotionTemplate{m, as_template(step_pattern(s, 0, 0.5)->shape)};
    };
    templates = {make(MotionType::forward, 0.6, 0), make(MotionType::backward, -0.6, 0),
                 make(MotionType::turning, 0, 0), make(MotionType::stairs_up, 0, 0.8)};
  }
};

// Feeds steps of 0.5 s from t0: vertical cos (amplitude a), surge −s·sin, yaw rate w; device
// frame = walking frame (x forward, y left, z up).
void feed(MotionClassifier& c, double t0, int steps, double a, double s, double second, double w,
          double rate_hz = 100) {
  for (double t = t0; t < t0 + 0.5 * steps; t += 1 / rate_hz) {
    const double x = 2 * kPi * (t - t0) / 0.5;
    c.add_sample(t, {-s * std::sin(x), 0, kG + a * (std::cos(x) + second * std::cos(2 * x))},
                 {0, 0, 1}, {1, 0, 0});
    c.add_yaw(t, w);
  }
}

TEST(EngineMotionClassifier, NearestTemplateAmongThePossibleMotions) {
  const HandMade d;
  MotionClassifierSettings s;
  s.dictionary = d.templates;
  {
    MotionClassifier c(s);
    feed(c, 0, 4, 2.0, 1.2, 0, 0);
    const MotionResult r = c.classify(1.0, 1.5);
    EXPECT_EQ(r.type, MotionType::forward);
    EXPECT_DOUBLE_EQ(r.azimuth_offset_rad, 0);
    EXPECT_GT(r.confidence, 0.1);
  }
  {
    MotionClassifier c(s);
    feed(c, 0, 4, 2.0, -1.2, 0, 0);
    const MotionResult r = c.classify(1.0, 1.5);
    EXPECT_EQ(r.type, MotionType::backward);
    EXPECT_DOUBLE_EQ(r.azimuth_offset_rad, kPi);
  }
  {  // No surge: the turning template fits best, but only a turning step may be turning.
    MotionClassifier c(s);
    feed(c, 0, 4, 1.0, 0, 0, 0);
    EXPECT_NE(c.classify(1.0, 1.5).type, MotionType::turning);
    MotionClassifier turning(s);
    feed(turning, 0, 4, 1.0, 0, 0, 80 * kPi / 180);  // 40° per step
    EXPECT_NEAR(turning.rotation_rad(1.0, 1.5), 40 * kPi / 180, 1e-3);
    const MotionResult r = turning.classify(1.0, 1.5);
    EXPECT_EQ(r.type, MotionType::turning);
    EXPECT_FALSE(displaces(r.type));
  }
  {  // A stairs pattern; a level vertical rate rules stairs out, a climbing one rules them in.
    MotionClassifier c(s);
    feed(c, 0, 4, 2.0, 0, 0.8, 0);
    EXPECT_EQ(c.classify(1.0, 1.5).type, MotionType::stairs_up);
    EXPECT_NE(c.classify(1.0, 1.5, 0.0).type, MotionType::stairs_up);
    MotionClassifier f(s);
    feed(f, 0, 4, 2.0, 1.2, 0, 0);
    EXPECT_EQ(f.classify(1.0, 1.5, 0.3).type, MotionType::stairs_up);
    EXPECT_EQ(f.classify(1.0, 1.5, 0.1).type, MotionType::forward);  // between: the pattern
  }
}

TEST(EngineMotionClassifier, StandingAndUnassessedSteps) {
  MotionClassifier c;
  feed(c, 0, 4, 0.05, 0.05, 0, 0);  // sway-sized accelerations
  const MotionResult r = c.classify(1.0, 1.5);
  EXPECT_EQ(r.type, MotionType::standing);
  EXPECT_GT(r.confidence, 0.5);
  // Beyond the buffered samples: not assessed, forward with no confidence.
  const MotionResult late = c.classify(3.0, 3.5);
  EXPECT_EQ(late.type, MotionType::forward);
  EXPECT_EQ(late.confidence, 0);
}

TEST(EngineMotionClassifier, RingStaysBounded) {
  MotionClassifier c;
  feed(c, 0, 1200, 2.0, 1.0, 0, 0.1);  // 10 minutes at 100 Hz
  EXPECT_LE(c.buffered(), 401u);       // history_s = 4 s
  EXPECT_GE(c.buffered(), 399u);
  EXPECT_EQ(c.classify(100, 100.5).confidence, 0);  // long gone
  EXPECT_EQ(c.classify(598.5, 599.0).type, MotionType::forward);
  MotionClassifier fast;
  feed(fast, 0, 20, 2.0, 1.0, 0, 0, 1000);  // 1 kHz: the sample bound applies
  EXPECT_LE(fast.buffered(), fast.settings().max_samples);
}

}  // namespace
}  // namespace traverse::engine
