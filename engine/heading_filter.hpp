#pragma once
// Compass and gyroscope covering for each other (seed §4). The gyroscope gives a smooth relative
// azimuth ψ_g (the integral of the bias-corrected rate about the vertical); the compass gives an
// absolute but disturbable one ψ_c. A two-state Kalman filter, updated once per step, estimates
//   o — the offset that turns ψ_g into a true azimuth (α = ψ_g + o), and
//   b — what remains of the gyroscope bias about the vertical (o drifts by −b per second),
// from the compass residual z = ψ_c − ψ_g whenever the compass is undisturbed. While it is
// disturbed the filter only predicts: the gyroscope bridges the gap and σ grows with time.

namespace traverse {

struct HeadingFilterSettings {
  double angle_random_walk_deg_sqrt_s = 0.15;    // gyroscope white noise integrated into ψ_g
  double bias_random_walk_deg_s_sqrt_s = 0.004;  // slow wander of the bias
  double initial_bias_sigma_deg_s = 0.3;         // after a still period (b̄ known)
  double unknown_bias_sigma_deg_s = 1.5;         // no still period yet
};

struct HeadingFilter {
  HeadingFilterSettings settings;
  double o = 0, b = 0;  // rad, rad/s
  double p_oo = 0, p_ob = 0, p_bb = 0;
  bool initialised = false;

  void initialise(double offset_rad, double sigma_rad, bool bias_known);
  void predict(double dt_s);
  // Extra uncertainty of ψ_g not due to time: turns about a tilted axis, scale factor.
  void add_offset_variance(double var_rad2) { p_oo += var_rad2; }
  // Innovation of a compass residual z against the prediction, wrapped to (−π, π].
  double innovation(double z_rad) const;
  double innovation_sigma(double sigma_z_rad) const;
  void update(double z_rad, double sigma_z_rad);
  double sigma_offset() const;
};

double wrap_pi(double a);   // (−π, π]
double wrap_2pi(double a);  // [0, 2π)

}  // namespace traverse
