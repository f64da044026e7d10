#pragma once
// Post-processing with GNSS (seed §5: the GPS position "will also help updating the different
// parameters used in the step and speed estimation, the misalignment"): the walk is dead
// reckoning X (the steps' lengths and azimuths, chained) plus an offset o that the fixes and the
// known points observe, smoothed over the whole walk (Rauch–Tung–Striebel).
//
// Why not independent fixes in the traverse adjustment: dead reckoning's error is not white per
// step but systematic over minutes (a compass bent by a rail, a walker's stride on a slope), and
// a receiver's error is not white per fix but wanders for tens of seconds. Modelled as such, a
// long run of good fixes dominates the walk while the steps shape it between them.
//
// State, per node (every step's end and every measurement's time):
//   o = (o_e, o_n)  truth − DR at the node, m;
//   k               DR's scale error (the step model's), dimensionless;
//   θ               DR's heading error, rad (clockwise);
//   b = (b_e, b_n)  the receiver's error, m.
// Between nodes DR moves by ΔX:
//   o' = o + k ΔX + θ (ΔX_n, −ΔX_e) + w,  w ~ N(0, σ_d² I · |ΔX|/d)   (the seed's Eq. of §5,
//        linearised in the step model's scale and the azimuth: dE = d cos α dα, dN = −d sin α dα)
//   k, θ random walks over the distance walked;
//   b' = ρ b + √(1 − ρ²) σ_f n,  ρ = exp(−Δt / τ_f)   (first-order Gauss–Markov).
// A fix observes z = fix − DR(t) = o + b; a known point z = o (its own σ).
#include <vector>

#include "engine/step.hpp"

namespace traverse::engine {

struct OffsetMeasurement {
  double t = 0;
  double e_m = 0, n_m = 0;  // the point's coordinates, traverse frame
  double sigma_m = 0;       // a fix: the σ per axis of its error; a known point: its σ
  bool fix = true;          // a receiver's fix (its error correlated in time) or a known point
};

struct GnssSmootherSettings {
  // k and θ wander as the walk goes on: a stride changes with slope and pace by ±5 % within
  // 100 m (seed §3's model holds pace, not gradient), a compass meets local fields of several µT
  // (parked cars, rails, steel: ±5° of a 20 µT horizontal field) that change over tens of
  // metres. As random walks: σ² per metre walked.
  double scale_walk_per_m = 0.05 * 0.05 / 100.0;
  double heading_walk_rad2_per_m = (5 * 0.0174533) * (5 * 0.0174533) / 100.0;
  // The step model's spread between walkers (seed §3: ±10 % for a given frequency).
  double prior_sigma_scale = 0.10;
  // The first linearisation's heading prior: none worth the name (an uncalibrated compass is off
  // by tens of degrees, and says it is not); the fixes decide it and the later ones refine it.
  double unknown_heading_sigma_rad = 1.0;
  // The first takes most of a large rotation (its scale prior holds back the part a rotation of
  // tens of degrees puts into the along-track term, 1 − cos θ), the second the rest, the third
  // is the fit that is kept.
  int linearisations = 3;
  // χ²(2) at 99 %: a fix further from the smoothed walk than this is an outlier (multipath).
  double gate = 9.21;
  // Smoothing again without the outliers found: a second round finds those the first one's
  // pull had hidden; a third is rarely needed.
  int outlier_rounds = 3;
  // The log's resolution (1e-6° is 0.11 m) and DR's position within the step at the fix's time.
  double measurement_floor_m = 0.11;
  // When the fixes are too few to tell their own correlation (below), Android's fused fixes'.
  double default_fix_correlation_s = 3.0;
  int min_fix_pairs = 10;  // ten seconds of 1 Hz fixes: their median rate to within a factor ~2
  // A walk spanning T s holds T / 2τ independent receiver errors (a first-order Gauss–Markov
  // error's equivalent number of samples); averaging them halves the fixes' error variance, as
  // issue 27 asks (0.7 of their RMS), only from 2 on: T ≥ 4τ. Below it (a receiver indoors,
  // whose error wanders for minutes) the fixes are one error for the whole walk; the smoother
  // then declines (ok = false) and the caller adjusts the traverse to them as known points.
  double min_correlation_times = 4.0;
};

struct GnssSmootherResult {
  bool ok = false;  // false: nothing to smooth, or fixes the walk cannot average (above)
  // Per step (the same order), the smoothed position and its covariance, traverse frame.
  std::vector<double> e, n, var_e, var_n, cov_en;
  double start_e = 0, start_n = 0;  // before the first step
  double fix_correlation_s = 0;     // τ_f, from the scatter of consecutive fixes
  int fixes_used = 0, fixes_rejected = 0;
};

// `steps` are the DR observations (length, azimuth, σ); their e/n are not read. The
// measurements in any order; fixes' σ per axis (for Android's 68 % radius h: h / 1.515).
GnssSmootherResult smooth_with_gnss(const std::vector<Step>& steps,
                                    std::vector<OffsetMeasurement> measurements,
                                    const GnssSmootherSettings& settings = {});

}  // namespace traverse::engine
