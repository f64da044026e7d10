#pragma once
// A simulated walk through the engine's step detector and the motion classifier, plumbed as the
// engine does it: the up direction from GravityEstimate (accelerometer and gyroscope), the
// forward direction from the declared forward axis (BodyFrame) levelled and turned by the
// misalignment, the gyroscope's rate about that up direction. Each detected step is matched to
// the nearest true step by time (the foot strike); none within kMatchS, or inside a still
// period, means the walker was standing.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "engine/attitude.hpp"
#include "engine/body_frame.hpp"
#include "engine/motion_classifier.hpp"
#include "engine/step_detector.hpp"
#include "sim/simulator.hpp"

namespace traverse::testing {

inline constexpr double kMatchS = 0.3;

struct ClassifiedStep {
  engine::StepEvent event;
  engine::MotionResult result;
  std::optional<engine::StepPattern> pattern;
  engine::MotionType truth = engine::MotionType::standing;
  double truth_dt_s = 0;  // |detected − true foot strike|
};

inline engine::MotionType truth_at(const sim::Truth& truth, double t, double* dt_out = nullptr) {
  double best = std::numeric_limits<double>::infinity();
  engine::MotionType m = engine::MotionType::standing;
  for (const sim::TruthStep& s : truth.steps)
    if (std::abs(s.t - t) < best) {
      best = std::abs(s.t - t);
      m = s.motion;
    }
  for (const auto& [a, b] : truth.still)
    if (t >= a && t <= b) best = std::numeric_limits<double>::infinity();
  if (dt_out) *dt_out = best;
  return best <= kMatchS ? m : engine::MotionType::standing;
}

// misalignment_rad: what the caller believes (default: the truth).
inline std::vector<ClassifiedStep> classify_walk(
    const sim::Simulation& sim, const engine::MotionClassifierSettings& settings = {},
    std::optional<double> misalignment_rad = {}) {
  const engine::Session& s = sim.session;
  // The truth's device axis points clockwise of the walk; the engine's misalignment is the
  // clockwise angle from the axis to the walk (tests/e2e/misalignment_test.cpp).
  const double misalignment =
      misalignment_rad.value_or(-sim.truth.misalignment_deg * std::acos(-1.0) / 180.0);
  engine::GravityEstimate gravity;
  engine::StepDetector detector;
  engine::MotionClassifier classifier(settings);
  std::optional<engine::BodyFrame> body;
  std::vector<ClassifiedStep> out;
  auto decide = [&] {
    for (const engine::StepEvent& e : detector.take_steps()) {
      ClassifiedStep c;
      c.event = e;
      c.result = classifier.classify(e.t_start, e.t);
      c.pattern = classifier.pattern(e.t_start, e.t);
      c.truth = truth_at(sim.truth, e.t, &c.truth_dt_s);
      out.push_back(c);
    }
  };
  std::size_t g = 0;
  for (std::size_t i = 0; i < s.accelerometer.size(); ++i) {
    const double t = s.accelerometer.t[i];
    for (; g < s.gyroscope.size() && s.gyroscope.t[g] <= t; ++g) {
      const engine::Vec3 w{s.gyroscope.x[g], s.gyroscope.y[g], s.gyroscope.z[g]};
      gravity.update_gyro(s.gyroscope.t[g], w);
      if (gravity.initialised) classifier.add_yaw(s.gyroscope.t[g], dot(w, gravity.up));
    }
    const engine::Vec3 f{s.accelerometer.x[i], s.accelerometer.y[i], s.accelerometer.z[i]};
    gravity.update_accel(t, f);
    detector.update(t, f.x, f.y, f.z);
    if (!body) body = engine::BodyFrame::from_forward_axis(s.device.forward_axis, gravity.up);
    if (const auto forward = walking_forward(gravity.up, body->x_axis, misalignment))
      classifier.add_sample(t, f, gravity.up, *forward);
    decide();
  }
  detector.finish();
  decide();
  return out;
}

}  // namespace traverse::testing
