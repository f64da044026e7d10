#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/disturbance.hpp"

namespace traverse::engine {
namespace {

// One step of 20 magnetometer samples at a constant magnitude and dip.
StepMagnetics steady_step(double magnitude_ut, double dip_deg) {
  StepMagnetics m;
  for (int i = 0; i < 20; ++i) m.add(magnitude_ut, dip_deg);
  return m;
}

TEST(StepMagnetics, AddAccumulatesSums) {
  StepMagnetics m;
  m.add(40, 60);
  m.add(50, 70);
  EXPECT_EQ(m.samples, 2);
  EXPECT_DOUBLE_EQ(m.sum_magnitude, 90);
  EXPECT_DOUBLE_EQ(m.sum_sq_magnitude, 1600 + 2500);
  EXPECT_DOUBLE_EQ(m.sum_dip, 130);
  EXPECT_DOUBLE_EQ(m.sum_sq_dip, 3600 + 4900);
}

TEST(DisturbanceDetector, ConstantFieldIsClean) {
  DisturbanceDetector d;
  for (int k = 0; k < 10; ++k) {
    EXPECT_FALSE(d.update(steady_step(48, 60), false)) << "step " << k;
    EXPECT_NEAR(d.last_magnitude_rms_ut, 0.0, 1e-6);
    EXPECT_NEAR(d.last_dip_rms_deg, 0.0, 1e-6);
  }
  EXPECT_FALSE(d.disturbed);
}

TEST(DisturbanceDetector, MagnitudeVaryingWithinAStep) {
  // Magnitudes alternating 40/56 µT: RMS about the mean 8 µT, above the threshold.
  StepMagnetics bad;
  for (int i = 0; i < 20; ++i) bad.add(i % 2 ? 56 : 40, 60);
  DisturbanceDetector d;
  ASSERT_LT(d.settings.magnitude_rms_ut, 8.0);
  EXPECT_TRUE(d.update(bad, false));
  EXPECT_NEAR(d.last_magnitude_rms_ut, 8.0, 1e-9);

  // 46/50 µT: RMS 2 µT, below it (a walking phone's clean field varies by 1–2 µT).
  StepMagnetics fine;
  for (int i = 0; i < 20; ++i) fine.add(i % 2 ? 50 : 46, 60);
  DisturbanceDetector e;
  ASSERT_GT(e.settings.magnitude_rms_ut, 2.0);
  EXPECT_FALSE(e.update(fine, false));
  EXPECT_NEAR(e.last_magnitude_rms_ut, 2.0, 1e-9);
}

TEST(DisturbanceDetector, MagnitudeStepAcrossTheThreeStepWindow) {
  // Two steps at 48 µT and one at 60 µT (20 samples each): deviations −4 (2/3 of the samples)
  // and +8 (1/3): RMS = √(2/3·16 + 1/3·64) = √32 = 5.657 µT.
  DisturbanceDetector d;
  ASSERT_LT(d.settings.magnitude_rms_ut, std::sqrt(32.0));
  EXPECT_FALSE(d.update(steady_step(48, 60), false));
  EXPECT_FALSE(d.update(steady_step(48, 60), false));
  EXPECT_TRUE(d.update(steady_step(60, 60), false));
  EXPECT_NEAR(d.last_magnitude_rms_ut, std::sqrt(32.0), 1e-9);
}

TEST(DisturbanceDetector, ThresholdIsTheSetting) {
  // 48, 48, 56 µT: RMS √(384/27) = 3.7712 µT. Disturbed with the seed's 3 µT, not with 4 µT.
  for (double threshold : {3.0, 4.0}) {
    DisturbanceDetector d;
    d.settings.magnitude_rms_ut = threshold;
    d.update(steady_step(48, 60), false);
    d.update(steady_step(48, 60), false);
    EXPECT_EQ(d.update(steady_step(56, 60), false), threshold < 3.7712) << threshold;
    EXPECT_NEAR(d.last_magnitude_rms_ut, std::sqrt(384.0 / 27.0), 1e-9);
  }
}

TEST(DisturbanceDetector, DipVariationAboveFiveDegrees) {
  // Dip 60°, 60°, 72°: RMS √32 = 5.657° > 5°.
  DisturbanceDetector d;
  d.update(steady_step(48, 60), false);
  d.update(steady_step(48, 60), false);
  EXPECT_TRUE(d.update(steady_step(48, 72), false));
  EXPECT_NEAR(d.last_dip_rms_deg, std::sqrt(32.0), 1e-9);
  EXPECT_NEAR(d.last_magnitude_rms_ut, 0.0, 1e-6);

  // Dip 60°, 60°, 70°: RMS √(200/9) = 4.714° < 5°.
  DisturbanceDetector e;
  e.update(steady_step(48, 60), false);
  e.update(steady_step(48, 60), false);
  EXPECT_FALSE(e.update(steady_step(48, 70), false));
  EXPECT_NEAR(e.last_dip_rms_deg, std::sqrt(200.0 / 9.0), 1e-9);
}

TEST(DisturbanceDetector, RateDisagreementAloneIsADisturbance) {
  DisturbanceDetector d;
  EXPECT_FALSE(d.update(steady_step(48, 60), false));
  EXPECT_TRUE(d.update(steady_step(48, 60), true));
}

TEST(DisturbanceDetector, RecoversOnlyWhenTheWindowIsCleanForLongEnough) {
  // window_steps = 3, clean_steps_to_recover = 2. The 60 µT step k = 3 stays in the window for
  // steps 3, 4, 5; steps 6 and 7 are clean windows, and only after the second is the compass
  // trusted again.
  DisturbanceDetector d;
  std::vector<bool> got;
  for (int k = 0; k < 10; ++k) got.push_back(d.update(steady_step(k == 3 ? 60 : 48, 60), false));
  const std::vector<bool> expected = {false, false, false, true,  true,
                                      true,  true,  false, false, false};
  EXPECT_EQ(got, expected);
}

TEST(DisturbanceDetector, RecoveryAfterARateDisagreementNeedsCleanSteps) {
  // The magnetics are clean throughout, so only the clean-run count delays the recovery.
  DisturbanceDetector d;
  std::vector<bool> got;
  for (int k = 0; k < 7; ++k) got.push_back(d.update(steady_step(48, 60), k == 2));
  const std::vector<bool> expected = {false, false, true, true, false, false, false};
  EXPECT_EQ(got, expected);
}

TEST(DisturbanceDetector, SettingsChangeWindowAndRecovery) {
  // A one-step window and one clean step to recover: the bad step is forgotten at once.
  DisturbanceDetector d;
  d.settings.window_steps = 1;
  d.settings.clean_steps_to_recover = 1;
  std::vector<bool> got;
  for (int k = 0; k < 5; ++k) got.push_back(d.update(steady_step(k == 2 ? 60 : 48, 60), false));
  // With a one-step window a constant 60 µT step is itself steady: nothing is detected.
  EXPECT_EQ(got, std::vector<bool>(5, false));

  DisturbanceDetector e;
  e.settings.clean_steps_to_recover = 4;
  got.clear();
  for (int k = 0; k < 10; ++k) got.push_back(e.update(steady_step(48, 60), k == 1));
  const std::vector<bool> expected = {false, true,  true,  true,  true,
                                      false, false, false, false, false};
  EXPECT_EQ(got, expected);
}

TEST(DisturbanceDetector, StepWithoutSamplesDoesNotDisturb) {
  DisturbanceDetector d;
  EXPECT_FALSE(d.update(StepMagnetics{}, false));
  EXPECT_EQ(d.last_magnitude_rms_ut, 0.0);
}

}  // namespace
}  // namespace traverse::engine
