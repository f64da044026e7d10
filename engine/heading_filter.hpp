#pragma once
// Compass and gyroscope covering for each other (seed §4). The gyroscope gives a smooth relative
// azimuth ψ_g (the integral of the bias-corrected rate about the vertical); the compass gives an
// absolute but disturbable one ψ_c. A Kalman filter, updated once per step, estimates
//   o — the offset that turns ψ_g into a true azimuth (α = ψ_g + o), and
//   b — what remains of the gyroscope bias about the vertical (o drifts by −b per second),
// from the compass residual z = ψ_c − ψ_g whenever the compass is undisturbed. While it is
// disturbed the filter only predicts: the gyroscope bridges the gap and σ grows with time.
//
// Indoors the compass error is not white: steel and wiring bend the field alike over much of a
// building, so the errors of many steps share a part that no number of them averages away. A
// third state
//   c — the compass's shared error, z = o + c + white noise,
// a Gauss–Markov process over the distance walked (correlation length D, σ_c), keeps the offset
// as uncertain as that shared part: the azimuth σ of every step says so, and the adjustment, the
// GNSS updates and the smoother weigh the traverse accordingly. σ_c = 0 is the two-state filter;
// the engine adds c once the fitted field's strength shows the building bends it.

#include "engine/angle.hpp"

namespace traverse::engine {

struct HeadingFilterSettings {
  double angle_random_walk_deg_sqrt_s = 0.15;    // gyroscope white noise integrated into ψ_g
  double bias_random_walk_deg_s_sqrt_s = 0.004;  // slow wander of the bias
  double initial_bias_sigma_deg_s = 0.3;         // after a still period (b̄ known)
  double unknown_bias_sigma_deg_s = 1.5;         // no still period yet
  // The shared compass error c: none by default (the engine adds it where the field is bent).
  // On the IPIN 2023 recordings correlation lengths of 5–40 m did worse than none, 100–1000 m
  // about alike: what varies from one stretch to the next is left to each step's white noise.
  double compass_error_sigma_deg = 0.0;   // σ_c
  double compass_error_length_m = 500.0;  // D: c decorrelates as exp(−distance / D)
};

struct HeadingFilter {
  HeadingFilterSettings settings;
  double o = 0, b = 0, c = 0;  // rad, rad/s, rad
  double p_oo = 0, p_ob = 0, p_bb = 0, p_oc = 0, p_bc = 0, p_cc = 0;
  bool initialised = false;

  // From a first compass residual z (= o + c) of white σ `sigma_rad`.
  void initialise(double offset_rad, double sigma_rad, bool bias_known);
  // The gyroscope's azimuth is no longer tied to the walking direction (the device was turned
  // over in the hand): the next compass residual initialises the filter again.
  void restart() { initialised = false; }
  // Over dt_s seconds in which the walker covered walked_m metres.
  void predict(double dt_s, double walked_m = 0);
  // From now on the compass carries a shared error of σ_c (rad), independent of the past.
  void add_compass_error(double sigma_c_rad);
  // The transition of c over walked_m metres: c' = φ c.
  double compass_error_decay(double walked_m) const;
  // Extra uncertainty of ψ_g not due to time: turns about a tilted axis, scale factor.
  void add_offset_variance(double var_rad2) { p_oo += var_rad2; }
  // Innovation of a compass residual z against the prediction o + c, wrapped to (−π, π].
  double innovation(double z_rad) const;
  double innovation_sigma(double sigma_z_rad) const;
  void update(double z_rad, double sigma_z_rad);
  // A measurement of the offset itself, free of the compass's error (the building's grid).
  void update_offset(double z_rad, double sigma_z_rad);
  double sigma_offset() const;
  // The state and covariance as the smoother's records keep them: p = (oo, ob, bb, oc, bc, cc).
  void save(double& o_out, double& b_out, double& c_out, double (&p)[6]) const;
};

}  // namespace traverse::engine
