// Handled or walked (engine/handling.hpp): a limb's swing, however wide, is walking; a device
// turned over persistently is handled; a walk's first step, which has no stride before it, is
// walked unless it turns the device over.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/handling.hpp"

namespace {

using traverse::engine::HandlingDetector;
using traverse::engine::Vec3;

constexpr double kPi = 3.14159265358979323846;
const Vec3 kUp{0, 0, 1};

// Steps every `step_s` from t0 for `steps` steps; the device's rate at t is rate(t). Returns the
// number of steps judged handled.
template <class Rate>
int handled_steps(Rate rate, double step_s, int steps, double t0 = 1.0) {
  HandlingDetector d;
  int handled = 0;
  double t = 0, next = t0, start = t0 - step_s;
  for (int k = 0; k < steps; t += 0.01) {
    d.on_gyro(t, rate(t), kUp);
    if (t >= next) {
      handled += d.handled(start, next);
      start = next;
      next += step_s;
      ++k;
    }
  }
  return handled;
}

TEST(Handling, AWideSwingAtTheStrideRhythmIsWalking) {
  // A hand swinging ±35° about the left axis (beyond the sim's ±30°) at 0.9 Hz: 1.2 rad a step.
  const double f = 0.9, a = 35 * kPi / 180;
  auto swing = [&](double t) { return Vec3{a * 2 * kPi * f * std::cos(2 * kPi * f * t), 0, 0}; };
  EXPECT_EQ(handled_steps(swing, 0.5 / f, 30), 0);
}

TEST(Handling, ADeviceTurnedOverIsHandled) {
  // A calibration gesture: turned over about one horizontal axis at 4 rad/s, "steps" every
  // 0.6 s. The first has no stride before it and turns 2.4 rad: more than any swing.
  auto turn = [](double) { return Vec3{4, 0, 0}; };
  EXPECT_EQ(handled_steps(turn, 0.6, 20), 20);
}

TEST(Handling, AWalksFirstStepNeedsNoStrideBeforeIt) {
  // Leaving standing: the thigh swings 1.5 rad in the first step, then ±20° a stride.
  const double f = 0.9, a = 20 * kPi / 180;
  auto walk = [&](double t) {
    if (t < 1.0) return Vec3{t > 0.45 ? 1.5 / 0.55 : 0.0, 0, 0};
    return Vec3{a * 2 * kPi * f * std::cos(2 * kPi * f * t), 0, 0};
  };
  EXPECT_EQ(handled_steps(walk, 0.5 / f, 20), 0);
}

}  // namespace
