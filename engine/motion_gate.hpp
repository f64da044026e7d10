#pragma once
// What the engine believes of the motion classifier (motion_classifier.hpp). Its dictionary
// is learnt on simulated gaits; on real walks (the IPIN 2023 recordings: phones held in front,
// always walking forward) it also calls forward steps backward, sideways or stairs, with small
// margins (median 0.02–0.06) where the simulated non-forward steps it gets right have 0.1 and
// more; and steps of a phone waved about (a calibration gesture) match anything, at three to
// six times the walking acceleration. So a step that is not forward is believed when
//   - its margin over the runner-up is at least min_confidence, and its acceleration is within
//     max_relative_rms of the walker's forward steps (not the device being handled), or
//   - it is turning on the spot (the gyroscope turned it, the classifier says so with any
//     margin) and its acceleration is under turning_relative_rms of walking: feet shuffling in
//     place, not a corner taken in stride.
// Stairs, where there is a barometer, are what it says: stairs when the altitude model is on
// stairs (by the sign of the rise), or when the classifier says stairs and the barometer rises
// or falls the same way at least at stairs_rate (the model lags a flight's first steps);
// never on level ground. Without a barometer the classifier's stairs need the margin above.
// Otherwise the step is forward. The walker's forward-step acceleration is an exponential mean.
#include <optional>

#include "engine/motion_type.hpp"

namespace traverse::engine {

struct MotionGateSettings {
  double min_confidence = 0.08;
  double max_relative_rms = 1.6;
  double turning_relative_rms = 0.6;
  double memory_steps = 20;       // of the forward-step acceleration mean
  double stairs_rate_mps = 0.12;  // a stair of 17 cm every 0.7 s is 0.24 m/s
};

// What the barometer says about one step, when there is one.
struct VerticalEvidence {
  bool on_stairs = false;  // the altitude model is on stairs ...
  double rise_m = 0;       // ... this way
  double rate_mps = 0;     // the barometer's own rate
};

struct MotionGate {
  MotionGateSettings settings;
  double walking_rms = 0;  // m/s², of the forward steps so far (0: none yet)

  // The classifier's decision for one step, its margin and the step's RMS acceleration (of its
  // pattern, gravity removed); returns the motion believed.
  MotionType update(MotionType classified, double confidence, double rms_mps2,
                    const std::optional<VerticalEvidence>& barometer = std::nullopt);
};

}  // namespace traverse::engine
