#pragma once
// Gyroscope bias (seed §4.2). While the walker stands still the gyroscope should sense no
// rotation (Earth rate neglected), so over a still period of n intervals
//   b̄ = (φ_start − φ_end) / ΔT = (1/n) Σ b_i,
// the mean of the rates. Every later still period refines b̄, weighed by its length against the
// running estimate (a Kalman filter across periods, the bias wandering slowly between them);
// the heading filter then tracks what remains about the vertical axis with the compass.
#include <array>

#include "engine/vec3.hpp"

namespace traverse::engine {

struct StillSettings {
  double tau_s = 0.4;              // smoothing of the motion statistics
  double accel_sigma_mps2 = 0.12;  // |f| fluctuation below this is standing still
  double gyro_sigma_rad_s = 0.03;  // rate fluctuation below this is standing still
  double gyro_max_rad_s = 0.2;     // a steady turn is not a still period, whatever its noise
  double settle_s = 0.8;           // still for this long before samples count
};

// Is the device at rest? Exponential statistics only: bounded and constant-time.
struct StillDetector {
  StillSettings settings;
  double t_accel = 0, t_gyro = 0;  // each stream's own clock: loggers often stamp both alike
  double accel_mean = 0, accel_var = 1;
  Vec3 gyro_mean{};
  double gyro_var = 1;
  double still_since = -1;  // start of the current still period, −1 while moving
  bool accel_seen = false, gyro_seen = false;

  void update_accel(double t, Vec3 f);
  void update_gyro(double t, Vec3 w);
  bool still(double t) const { return still_since >= 0 && t - still_since >= settings.settle_s; }

 private:
  void judge(double t);
};

struct GyroBiasSettings {
  double min_still_s = 2.0;  // a shorter period is too noisy to estimate b̄ from
  // A standing walker still sways: the device's attitude wanders by about this much over a still
  // period, so its mean rate is off by up to sway / duration. Each period (a long one in pieces
  // of 4 min_still_s) counts by that variance, (sway / T)², against the running estimate's,
  // which grows as the bias wanders (temperature) between periods.
  double sway_rad = 0.005;                 // 0.3°
  double bias_walk_rad_s_sqrt_s = 3.5e-5;  // 0.05°/s in 10 minutes
};

struct GyroBias {
  GyroBiasSettings settings;
  Vec3 bias{};         // rad/s, device frame
  bool known = false;  // from a still period or a stored calibration
  bool from_stored = false;
  int still_periods = 0;
  double still_time_s = 0;  // total time of the still periods used

  void set_stored(Vec3 b);
  // Feeds one gyroscope sample; `still` says whether the device is at rest now.
  void update(double t, Vec3 w, bool still);

 private:
  void close_period();
  Vec3 sum_{};
  int count_ = 0;
  double t_first_ = 0, t_last_ = 0;
  double var_ = 0, t_estimate_ = 0;  // the estimate's variance per axis, (rad/s)², and its time
};

}  // namespace traverse::engine
