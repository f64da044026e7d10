#pragma once
// The belt unit's body frame of the seed (§3): x forward (walking direction), y right, z down.
// Its attitude is pitch ϕ and roll θ of the Yaw(ψ)-Pitch(ϕ)-Roll(θ) sequence: a body vector b is
// levelled by h = Ry(ϕ)·Rx(θ)·b, so pitch is positive nose (x) up and roll positive right (y)
// side down. Devices report in Android's frame (x right, y up the screen, z out of the screen)
// and declare which of their axes points forward.
#include <string_view>

#include "engine/vec3.hpp"

namespace traverse::engine {

struct Attitude {
  double pitch = 0;  // ϕ, rad
  double roll = 0;   // θ, rad
};

// Pitch and roll from the specific force in the body frame (what an accelerometer reads, +g
// upwards at rest): a level unit reads f = (0, 0, −g); in general f = g·(sinϕ, −cosϕ·sinθ,
// −cosϕ·cosθ).
Attitude attitude_from_gravity(Vec3 f_body);

// The same attitude as the sines and cosines Eq. 1 uses, read straight off the gravity vector
// (no angle in between: the per-sample path of the compass needs no trigonometry).
struct AttitudeTrig {
  double sin_pitch = 0, cos_pitch = 1, sin_roll = 0, cos_roll = 1;
  Attitude angles() const;
};
AttitudeTrig attitude_trig_from_gravity(Vec3 f_body);

// A signed permutation of the device axes: each body axis is a ± device axis.
struct BodyFrame {
  Vec3 x_axis{0, 1, 0};  // body axes expressed in device coordinates
  Vec3 y_axis{1, 0, 0};
  Vec3 z_axis{0, 0, -1};

  // The forward axis ("+x", "-x", "+y", "-y", "+z" or "-z") becomes body x; body z is the ±
  // device axis orthogonal to it that points most nearly down for the mean specific force (so
  // pitch and roll stay small in the nominal carrying position); y = z × x. Throws
  // std::invalid_argument for any other axis name, a non-finite or zero mean specific force, or
  // one within 10° of the forward axis (down is then undetermined).
  static BodyFrame from_forward_axis(std::string_view axis, Vec3 mean_specific_force_device);

  Vec3 to_body(Vec3 device) const {
    return {dot(x_axis, device), dot(y_axis, device), dot(z_axis, device)};
  }
};

}  // namespace traverse::engine
