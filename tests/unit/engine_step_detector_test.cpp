#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "engine/step_detector.hpp"

namespace traverse::engine {
namespace {

constexpr double kG = 9.81;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Specific force along the device's "up" (gravity plus the vertical bounce of the body) at t.
using Vertical = std::function<double(double)>;

struct Recording {
  std::vector<StepEvent> steps;
  std::vector<double> decided_at;  // input time at which each step came out of take_steps()
  bool walking_at_end = false;
};

// Feeds `vertical` along a tilted "up" axis of the device (so no axis carries gravity alone),
// with per-axis white noise, at the sample times `times`.
Recording feed(const std::vector<double>& times, const Vertical& vertical, double noise_mps2,
               unsigned seed = 1, StepDetectorSettings settings = {}) {
  const double ux = 0.3, uy = 0.55, uz = std::sqrt(1.0 - ux * ux - uy * uy);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_mps2);
  StepDetector detector(settings);
  Recording run;
  for (const double t : times) {
    const double v = vertical(t);
    detector.update(t, ux * v + noise(rng), uy * v + noise(rng), uz * v + noise(rng));
    for (const StepEvent& e : detector.take_steps()) {
      run.steps.push_back(e);
      run.decided_at.push_back(t);
    }
  }
  run.walking_at_end = detector.walking();
  detector.finish();
  for (const StepEvent& e : detector.take_steps()) {
    run.steps.push_back(e);
    run.decided_at.push_back(times.back());
  }
  return run;
}

std::vector<double> even_times(double t0, double t1, double rate_hz) {
  std::vector<double> times;
  for (double t = t0; t <= t1; t += 1.0 / rate_hz) times.push_back(t);
  return times;
}

// Walking at `f` Hz between t0 and t1: a heel-strike bounce at the step frequency, a weaker
// stride component (left and right legs differ) and a harmonic; standing before and after.
Vertical gait(double f, double t0, double t1, double amplitude = 2.0) {
  return [=](double t) {
    if (t < t0 || t > t1) return kG;
    const double phase = kTwoPi * f * (t - t0);
    return kG + amplitude * (std::sin(phase) + 0.25 * std::sin(0.5 * phase + 0.7) +
                             0.3 * std::sin(2.0 * phase + 0.4));
  };
}

// Peak times of the step fundamental: sin(2π f (t − t0)) = 1.
double nth_strike(double f, double t0, int k) {
  return t0 + (k + 0.25) / f;
}

TEST(StepDetector, PeriodicGaitAt1p8HzGives108Steps) {
  const Recording run = feed(even_times(0.0, 64.0, 100.0), gait(1.8, 2.0, 62.0), 0.05);
  ASSERT_NEAR(static_cast<double>(run.steps.size()), 108.0, 1.0);
  double sum_f = 0;
  for (std::size_t i = 0; i < run.steps.size(); ++i) {
    const StepEvent& e = run.steps[i];
    EXPECT_NEAR(e.frequency_hz, 1.0 / (e.t - e.t_start), 1e-9);
    if (i > 0) {
      EXPECT_EQ(e.t_start, run.steps[i - 1].t);
      EXPECT_GT(e.t, run.steps[i - 1].t);
    }
    EXPECT_GT(e.peak_mps2, 2.0);
    sum_f += e.frequency_hz;
  }
  EXPECT_NEAR(sum_f / static_cast<double>(run.steps.size()), 1.8, 0.02);
  // The first step is the first strike, emitted late but with its own time; the filter's delay
  // is compensated, so step times match the strikes.
  EXPECT_NEAR(run.steps.front().t, nth_strike(1.8, 2.0, 0), 0.05);
  for (std::size_t i = 0; i < run.steps.size(); ++i)
    EXPECT_NEAR(run.steps[i].t, nth_strike(1.8, 2.0, static_cast<int>(i)), 0.05) << i;
}

TEST(StepDetector, DecisionLatencyIsBoundedWhileWalking) {
  const StepDetectorSettings settings;
  const Recording run = feed(even_times(0.0, 40.0, 100.0), gait(1.8, 2.0, 38.0), 0.05, 2, settings);
  ASSERT_GT(run.steps.size(), 60u);
  // The first steps of a walk wait for the rhythm to be confirmed; later ones come quickly.
  for (std::size_t i = static_cast<std::size_t>(settings.confirm_steps); i + 1 < run.steps.size();
       ++i)
    EXPECT_LE(run.decided_at[i] - run.steps[i].t, 0.6) << "step " << i;
  EXPECT_GT(run.decided_at[0] - run.steps[0].t, 0.6);  // the confirmation delay is real
}

TEST(StepDetector, StepFrequencyRangeIsCovered) {
  for (const double f : {1.2, 1.5, 2.2, 2.6}) {
    const Recording run = feed(even_times(0.0, 44.0, 100.0), gait(f, 2.0, 42.0), 0.05);
    EXPECT_NEAR(static_cast<double>(run.steps.size()), 40.0 * f, 1.0) << f << " Hz";
    for (std::size_t i = 1; i < run.steps.size(); ++i)
      EXPECT_NEAR(run.steps[i].frequency_hz, f, 0.1 * f) << f << " Hz, step " << i;
  }
}

TEST(StepDetector, UnevenSamplingStillWorks) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dt(1.0 / 200.0, 1.0 / 50.0);  // 50–200 Hz, jittered
  std::vector<double> times;
  for (double t = 0.0; t <= 64.0; t += dt(rng)) times.push_back(t);
  const Recording run = feed(times, gait(1.8, 2.0, 62.0), 0.05, 3);
  ASSERT_NEAR(static_cast<double>(run.steps.size()), 108.0, 1.0);
  for (std::size_t i = 1; i < run.steps.size(); ++i)
    EXPECT_NEAR(run.steps[i].frequency_hz, 1.8, 0.15) << "step " << i;
}

TEST(StepDetector, StandingStillWithNoiseSwayAndBumpsGivesNothing) {
  // Sway (0.3 Hz, 0.2 m/s²), sensor noise and a few knocks and a pick-up, irregularly spaced:
  // knocks 1.5 m/s² for 0.15 s, a double tap 0.5 s apart, a lift with a 3 m/s² push.
  struct Bump {
    double t, duration, amplitude;
  };
  const std::vector<Bump> bumps = {{5.0, 0.15, 1.5},  {12.3, 0.15, -1.2}, {20.0, 0.1, 1.5},
                                   {20.5, 0.1, 1.5},  {31.7, 0.4, 3.0},   {32.3, 0.3, -2.0},
                                   {45.2, 0.15, 1.0}, {51.0, 0.2, 1.4}};
  const Vertical still = [&](double t) {
    double v = kG + 0.2 * std::sin(kTwoPi * 0.3 * t);
    for (const Bump& b : bumps)
      if (t >= b.t && t < b.t + b.duration)
        v += b.amplitude * std::sin(std::numbers::pi * (t - b.t) / b.duration);
    return v;
  };
  const Recording run = feed(even_times(0.0, 60.0, 100.0), still, 0.08, 4);
  EXPECT_TRUE(run.steps.empty()) << run.steps.size() << " steps, first at t = "
                                 << (run.steps.empty() ? 0.0 : run.steps.front().t);
  EXPECT_FALSE(run.walking_at_end);
}

TEST(StepDetector, TurningThePhoneInTheHandGivesNothing) {
  // Gravity sweeps through the device frame (a slow rotation, 90° a second), with hand tremor.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  StepDetector detector;
  std::size_t n = 0;
  for (double t = 0.0; t <= 30.0; t += 0.01) {
    const double angle = 0.5 * std::numbers::pi * t;
    const double tremor = 0.3 * std::sin(kTwoPi * 1.7 * t) * std::exp(-0.1 * t);
    detector.update(t, (kG + tremor) * std::sin(angle) + noise(rng),
                    (kG + tremor) * std::cos(angle) * 0.6 + noise(rng),
                    (kG + tremor) * std::cos(angle) * 0.8 + noise(rng));
    n += detector.take_steps().size();
  }
  detector.finish();
  n += detector.take_steps().size();
  EXPECT_EQ(n, 0u);
}

TEST(StepDetector, AWalkEndsWhenThePersonStops) {
  // 20 s walking, 10 s standing, 20 s walking.
  const Vertical walk_stop_walk = [](double t) {
    return t < 22.0 ? gait(1.8, 2.0, 22.0)(t) : gait(1.8, 32.0, 52.0)(t);
  };
  StepDetector detector;
  std::vector<StepEvent> steps;
  bool walking_during_pause = true;
  for (double t = 0.0; t <= 54.0; t += 0.01) {
    detector.update(t, 0.0, 0.0, walk_stop_walk(t));
    for (const StepEvent& e : detector.take_steps()) steps.push_back(e);
    if (t > 25.0 && t < 31.0) walking_during_pause = walking_during_pause && detector.walking();
  }
  detector.finish();
  for (const StepEvent& e : detector.take_steps()) steps.push_back(e);
  EXPECT_FALSE(walking_during_pause);
  EXPECT_FALSE(detector.walking());
  ASSERT_NEAR(static_cast<double>(steps.size()), 72.0, 2.0);
  std::size_t first_of_second_walk = 0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    EXPECT_FALSE(steps[i].t > 22.5 && steps[i].t < 32.0) << "step at " << steps[i].t;
    if (steps[i].t > 32.0 && first_of_second_walk == 0) first_of_second_walk = i;
  }
  // A new walk starts afresh: its first step spans one step period, not the pause.
  ASSERT_GT(first_of_second_walk, 0u);
  EXPECT_NEAR(steps[first_of_second_walk].frequency_hz, 1.8, 0.2);
}

TEST(StepDetector, AGentleWalkAfterVigorousSwingsKeepsEveryStep) {
  // The IPIN 2023 recordings open with a calibration gesture: rhythmic swings of the phone some
  // ten times stronger than the steps of the walk that follows 20 s later. The walk must be
  // judged by its own steps, not by the swings' memory.
  const Vertical swings_then_walk = [](double t) {
    return t < 22.0 ? gait(1.4, 2.0, 22.0, 7.0)(t) : gait(1.6, 40.0, 70.0, 1.0)(t);
  };
  const Recording run = feed(even_times(0.0, 72.0, 100.0), swings_then_walk, 0.05);
  std::size_t walk_steps = 0;
  for (const StepEvent& e : run.steps) walk_steps += e.t > 39.0;
  EXPECT_NEAR(static_cast<double>(walk_steps), 48.0, 1.0);
}

TEST(StepDetector, WeakStepsOfATurnInTheWalksRhythmAreKept) {
  // 1.8 Hz for 40 s; at 20 s a turn of four steps whose bounce is a quarter of the others'.
  const Vertical walk_with_turn = [](double t) {
    const double a = t > 20.0 && t < 22.2 ? 0.25 : 1.0;
    return kG + a * (gait(1.8, 2.0, 42.0)(t) - kG);
  };
  const auto times = even_times(0.0, 44.0, 100.0);
  const Recording kept = feed(times, walk_with_turn, 0.05);
  StepDetectorSettings strict;
  strict.weak_step_share = 1.0;  // every candidate needs the full bar
  const Recording dropped = feed(times, walk_with_turn, 0.05, 1, strict);
  EXPECT_NEAR(static_cast<double>(kept.steps.size()), 72.0, 1.0);
  EXPECT_LE(dropped.steps.size() + 3, kept.steps.size());  // the turn's steps need the rhythm
  for (std::size_t i = 1; i < kept.steps.size(); ++i)
    EXPECT_LT(kept.steps[i].t - kept.steps[i - 1].t, 0.7) << "gap before " << kept.steps[i].t;
}

TEST(StepDetector, AGapInTheInputEndsTheWalk) {
  StepDetector detector;
  std::vector<StepEvent> steps;
  const Vertical walk = gait(1.8, 1.0, 40.0);
  for (double t = 0.0; t <= 41.0; t += 0.01) {
    if (t > 15.0 && t < 17.0) continue;  // 2 s without samples
    detector.update(t, 0.0, walk(t), 0.0);
    for (const StepEvent& e : detector.take_steps()) steps.push_back(e);
  }
  detector.finish();
  for (const StepEvent& e : detector.take_steps()) steps.push_back(e);
  for (const StepEvent& e : steps) EXPECT_LT(e.t - e.t_start, 1.0) << "step at " << e.t;
  EXPECT_NEAR(static_cast<double>(steps.size()), 39.0 * 1.8 - 2.0 * 1.8, 3.0);
}

TEST(StepDetector, BadSettingsAreAPreciseError) {
  StepDetectorSettings s;
  s.confirm_steps = 1;
  try {
    StepDetector d(s);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("confirm_steps"), std::string::npos) << e.what();
  }
  s = {};
  s.lowpass_hz = 60.0;
  EXPECT_THROW(StepDetector{s}, std::invalid_argument);
  s = {};
  s.max_interval_s = 0.3;
  EXPECT_THROW(StepDetector{s}, std::invalid_argument);
  s = {};
  s.weak_step_share = 0.0;
  EXPECT_THROW(StepDetector{s}, std::invalid_argument);
}

TEST(StepDetector, NonFiniteSamplesAreIgnored) {
  StepDetector detector;
  std::vector<StepEvent> steps;
  const Vertical walk = gait(1.8, 1.0, 31.0);
  for (double t = 0.0; t <= 32.0; t += 0.01) {
    const bool broken = std::fmod(t, 1.0) < 0.011;
    detector.update(t, broken ? NAN : 0.0, 0.0, walk(t));
    for (const StepEvent& e : detector.take_steps()) steps.push_back(e);
  }
  detector.finish();
  for (const StepEvent& e : detector.take_steps()) steps.push_back(e);
  EXPECT_NEAR(static_cast<double>(steps.size()), 54.0, 1.0);
}

}  // namespace
}  // namespace traverse::engine
