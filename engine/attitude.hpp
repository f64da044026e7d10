#pragma once
// Attitude from gravity (seed §3: "the knowledge of the horizontal plane ... by sensing the
// gravity vector"). The accelerometer alone sees gravity plus the walker's own accelerations; the
// gyroscope, where there is one, carries the gravity direction through them and the
// accelerometer slowly pulls it back (a complementary filter). Works for any placement: it
// estimates the up direction in the device frame, not a belt unit's pitch and roll.
#include "engine/vec3.hpp"

namespace traverse::engine {

struct GravitySettings {
  double tau_with_gyro_s = 1.5;   // accelerometer weight when the gyroscope carries attitude
  double tau_accel_only_s = 0.6;  // low-pass of the accelerometer alone: averages a step cycle
  double gate_mps2 = 3.0;         // samples whose |f| is this far from g pull less
};

struct GravityEstimate {
  GravitySettings settings;
  Vec3 up{0, 0, 1};  // unit vector in the device frame, opposite to gravity
  bool initialised = false;
  double t_accel = 0, t_gyro = 0;
  bool gyro_seen = false;
  unsigned rotations_ = 0;

  // Rotates the up vector with the device: a world-fixed vector seen from a frame turning at ω
  // changes as du/dt = −ω × u.
  void update_gyro(double t, Vec3 omega_rad_s);
  // Pulls the up vector towards the measured specific force.
  void update_accel(double t, Vec3 f_mps2);
};

}  // namespace traverse::engine
