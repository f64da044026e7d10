#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/session.hpp"
#include "engine/step_length.hpp"

namespace traverse::engine {
namespace {

// Hand-computed from the documented ratios: leg = 0.53·H, b = 0.19/0.53 per m of leg,
// a = (0.415 − 0.19·1.8)/0.53 = 0.073/0.53 per m of leg.
TEST(StepLength, DefaultAdultIsTheNormalWalkAnchor) {
  const StepModel m = seed_step_model(kNaN, kNaN);  // 1.75 m: leg 0.9275 m
  EXPECT_NEAR(m.a_m, 0.12775, 1e-9);
  EXPECT_NEAR(m.b_m_per_hz, 0.3325, 1e-9);
  EXPECT_NEAR(step_length(m, 1.8).length_m, 0.415 * 1.75, 1e-9);  // 0.72625
  EXPECT_NEAR(step_length(m, 1.5).length_m, 0.6265, 1e-9);
  EXPECT_NEAR(step_length(m, 2.2).length_m, 0.85925, 1e-9);
}

TEST(StepLength, ScalesWithHeight) {
  const StepModel m = seed_step_model(1.60, kNaN);  // leg 0.848 m
  EXPECT_NEAR(m.a_m, 0.1168, 1e-9);
  EXPECT_NEAR(m.b_m_per_hz, 0.304, 1e-9);
  EXPECT_NEAR(step_length(m, 1.8).length_m, 0.664, 1e-9);
}

TEST(StepLength, LegLengthIsPreferredOverHeight) {
  const StepModel m = seed_step_model(1.75, 1.0);
  EXPECT_NEAR(m.a_m, 0.073 / 0.53, 1e-9);
  EXPECT_NEAR(m.b_m_per_hz, 0.19 / 0.53, 1e-9);
  EXPECT_NEAR(step_length(m, 2.0).length_m, (0.073 + 0.38) / 0.53, 1e-9);  // 0.854717
  EXPECT_EQ(step_length(seed_step_model(kNaN, 1.0), 2.0).length_m, step_length(m, 2.0).length_m);
}

TEST(StepLength, SigmaFallsWithFrequencyAndFitsTable1) {
  const StepModel m = seed_step_model(kNaN, kNaN);
  EXPECT_NEAR(step_length(m, 1.8).sigma_m, 0.18 / 3.24, 1e-12);  // 5.56 cm
  // Table 1 means over 15 people: slow 9.9 cm, normal 5.1 cm, fast 3.7 cm.
  EXPECT_NEAR(step_length(m, 1.4).sigma_m, 0.099, 0.01);
  EXPECT_NEAR(step_length(m, 1.8).sigma_m, 0.051, 0.01);
  EXPECT_NEAR(step_length(m, 2.2).sigma_m, 0.037, 0.01);
  double previous = INFINITY;
  for (double f = 0.5; f <= 3.5; f += 0.05) {
    const double sigma = step_length(m, f).sigma_m;
    EXPECT_LT(sigma, previous) << "at f = " << f;
    previous = sigma;
  }
  // Independent of the person: the scatter in Table 1 is absolute.
  EXPECT_EQ(step_length(seed_step_model(1.5, kNaN), 2.0).sigma_m, step_length(m, 2.0).sigma_m);
}

TEST(StepLength, ClampsFrequencyAndLength) {
  const StepModel m = seed_step_model(kNaN, kNaN);
  const StepLength fast = step_length(m, 10.0);  // as at 3.5 Hz
  EXPECT_NEAR(fast.length_m, 0.12775 + 0.3325 * 3.5, 1e-9);
  EXPECT_NEAR(fast.sigma_m, 0.18 / 12.25, 1e-12);
  const StepLength slow = step_length(m, 0.1);  // as at 0.5 Hz
  EXPECT_NEAR(slow.length_m, 0.294, 1e-9);
  EXPECT_NEAR(slow.sigma_m, 0.72, 1e-12);
  EXPECT_EQ(step_length(m, -3.0).length_m, slow.length_m);
  // A long leg running fast would exceed 1.5 m (1.949 m); a short one dawdling would be 7.9 cm.
  EXPECT_EQ(step_length(seed_step_model(kNaN, 1.4), 3.5).length_m, 1.5);
  EXPECT_EQ(step_length(seed_step_model(kNaN, 0.25), 0.5).length_m, 0.1);
}

TEST(StepLength, ImplausibleInputIsAPreciseError) {
  try {
    seed_step_model(175.0, kNaN);  // centimetres by mistake
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("height_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("175"), std::string::npos) << e.what();
  }
  EXPECT_THROW(seed_step_model(kNaN, 0.0), std::invalid_argument);
  EXPECT_THROW(seed_step_model(-1.7, kNaN), std::invalid_argument);
  EXPECT_THROW(seed_step_model(INFINITY, kNaN), std::invalid_argument);
  EXPECT_THROW(step_length(seed_step_model(kNaN, kNaN), kNaN), std::invalid_argument);
}

}  // namespace
}  // namespace traverse::engine
