#pragma once
// Handled or walked: is a step the accelerometer found a step of the walker, or the device
// being turned over while the walker stands (a calibration gesture, a phone taken out of a
// pocket)? Such "steps" say nothing of walking, and what the heading filter would learn from
// them (a bias fitted to a waved compass) would mislead the walk after.
//
// The amount of rotation does not tell them apart: a thigh swings a trouser pocket's phone
// through 40–45° every stride, an arm swings a hand's through ±20–30°, and a gesture turns the
// device as much. The rhythm does. A limb swings back and forth at the stride frequency, so over
// a stride (two steps: one swing there and back) its rotations cancel, however large they were.
// A gesture turns the device over persistently, about axes that do not reverse with the foot
// strikes, so over a stride they add up. The winding of a stride — the rotation rate about
// horizontal axes integrated as a vector in the device frame — is near zero for a swing and
// near the rotation's whole path for a gesture.
#include <cstddef>

#include "engine/fifo.hpp"
#include "engine/vec3.hpp"

namespace traverse::engine {

// What the device did over one step and over the stride that ends with it.
struct StepRotation {
  double path_rad = 0;     // rotation about horizontal axes, summed along the step
  double winding_rad = 0;  // |∫ω_h dt| over the stride: what a back-and-forth swing leaves
  bool stride = false;     // the previous step was walked just before: a whole stride is known
};

class HandlingDetector {
 public:
  // One gyroscope sample (bias removed, rad/s, device frame) with the up direction then.
  void on_gyro(double t, const Vec3& omega, const Vec3& up);
  // The step detector's step from t_start to t, in time order: true if the device was handled.
  bool handled(double t_start, double t);
  // The rotation over the step from t_start to t (the stride: from the step before it).
  StepRotation measure(double t_start, double t) const;

 private:
  struct Mark {
    double t = 0;
    double path_rad = 0;    // rotation about horizontal axes since the start
    Vec3 winding{0, 0, 0};  // ∫ω_h dt since the start
  };
  const Mark& mark_at(double t) const;

  Fifo<Mark> marks_;
  double t_gyro_ = -1e300, path_rad_ = 0;
  Vec3 winding_{0, 0, 0};
  double previous_start_ = -1e300, previous_end_ = -1e300;  // the last step judged
  bool handled_ = false;                                    // a spell of handling goes on
  int swing_strides_ = 0;  // in a spell: steps in a row whose stride came back like a swing
};

}  // namespace traverse::engine
