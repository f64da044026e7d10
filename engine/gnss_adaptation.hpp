#pragma once
// Sequential adaptation from good GNSS fixes (seed §5: the GPS position "will also help updating
// the different parameters used in the step and speed estimation, the misalignment"; fixes are
// intermittent, so the parameters are updated sequentially, pair of fixes by pair of fixes).
//
// Between two accepted fixes far enough apart (a baseline), along mostly straight walking:
//  - step length d = a + b·f: the GNSS distance |G| is Σ (a + b f_i) cos(α_i − β) over the
//    steps in between (β the DR chord's azimuth), linear in (a, b): a two-state Kalman filter;
//  - heading: azimuth(G) − β, σ = endpoint error / baseline, observes the offset o and its
//    drift ω together: a baseline walked at a mean time t̄ sees o + ω (t̄ − t₀), t₀ the first
//    baseline's. Where a compass holds the azimuth there is no drift (ω held at 0: the offset
//    alone); where the azimuth rests on the gyroscope alone (no magnetometer), what a still
//    period left of its bias turns the walk steadily (a few hundredths of a degree per second:
//    tens of degrees an hour), and ω is that drift. A two-state Kalman filter.
// Both are independent of what the caller applied: the length observation uses only the step
// frequencies, and the azimuths given here are those *before* this correction is added.
// Each endpoint is DR at the fix's time plus the mean (fix − DR) over the last few fixes, which
// averages the fixes' noise while DR carries the walk between them.
// The gyroscope scale factor is not estimated: a scale error κ turns the walk by κ per radian
// turned, which on a walk that keeps turning the same way (laps of a block: ψ a staircase in
// time) differs from a drift only by ±45° κ about the line, under a degree for κ = 2 %, against
// 6° of noise per baseline; an hour of baselines left κ's σ at ~2 %. Against the compass, turn
// by turn (straight runs before and after each corner), it fares no better: the compass's own
// heading-dependent error (±3–5° at a corner on the simulated hour walk) is several times what
// 1 % makes of a 90° turn, and 17 corners gave −2.4 ± 1.2 % for an exact gyroscope. So the scale
// stays an uncertainty (1 %, seed §4.2) that the heading filter carries.
#include <numbers>
#include <vector>

#include "engine/gnss_screening.hpp"
#include "engine/step_length.hpp"

namespace traverse::engine {

struct StepSample {
  double t = 0;             // s, foot strike (end of the step)
  double frequency_hz = 0;  // 1 / duration of the step
  double length_m = 0;      // the length DR used
  double azimuth_rad = 0;   // true azimuth of walk, clockwise from north, without this offset
};

// The learnt step model with its covariance: what is carried to the subject's next session.
struct StepModelEstimate {
  StepModel model;
  double var_a = 0, var_b = 0, cov_ab = 0;  // m², m²/Hz², m²/Hz
  int observations = 0;
  double distance_m = 0;  // total length of the baselines used
};

struct GnssAdaptationSettings {
  // Baselines: two endpoints averaged from 5 m fixes (σ 3.7 m each, below) give 21 % and 12°
  // at 25 m, which a walker covers in 20 s: most straight stretches of a street give one. A
  // baseline grows while the walk stays straight, up to the target (50 m: 10 %, 6°), and is used
  // at its longest; longer ones would leave too much of a walk unused at its end and at turns.
  double min_baseline_m = 25.0;
  double target_baseline_m = 50.0;
  double max_baseline_m = 200.0;         // a stretch still not good enough here is abandoned
  double max_sigma_per_baseline = 0.25;  // √(σ₁² + σ₂²) of the endpoints ≤ this × |G|
  double max_path_chord_ratio = 1.05;  // DR path / DR chord: straight-ish (1.05: a 36° bend midway)
  // Endpoints: up to this many accepted fixes within the window are averaged (10 s of walking
  // moves both ends of a baseline alike, so DR's errors over it cancel).
  int endpoint_fixes = 10;
  double endpoint_window_s = 11.0;
  // Successive fixes' errors are correlated: the mean of n has variance h²(ρ + (1 − ρ)/n).
  double fix_error_correlation = 0.5;
  double gate_sigma = 3.0;  // observations further than this from the prediction are rejected
  // Baselines that all fail the heading gate yet agree with each other (within gate_sigma of
  // their own σ) say the heading has diverged, not that the fixes are wrong: this many in a
  // row (a minute or so of straight walking; multipath does not keep one bearing that long)
  // re-initialise the offset at their mean.
  int heading_reset_baselines = 3;
  // Priors and how fast the parameters may wander (per √km of baselines, per √s).
  double prior_sigma_a_m = 0.15, prior_sigma_b_m_per_hz = 0.10;
  double walk_sigma_a_m_sqrt_km = 0.01, walk_sigma_b_m_per_hz_sqrt_km = 0.005;
  double between_sessions_sigma_a_m = 0.02, between_sessions_sigma_b_m_per_hz = 0.01;
  double prior_sigma_heading_deg = 15.0;
  double heading_walk_deg_sqrt_s = 0.01;
  // The drift: where a compass holds the azimuth it follows the compass, not the gyroscope's
  // bias, so there is none (σ 0: the offset alone); without one, what a still period leaves of
  // the bias about the vertical (0.01–0.1°/s on the simulated walks), and how it wanders with
  // the device's temperature.
  double prior_sigma_drift_deg_s = 0.0;
  double prior_sigma_drift_gyro_only_deg_s = 0.1;
  double drift_walk_deg_s_sqrt_s = 0.0001;
  double heading_model_sigma_deg = 1.0;  // DR's own azimuth error over a baseline
  double length_model_fraction = 0.01;   // DR's path-shape error, × path length
};

struct GnssAdaptation {
  GnssAdaptationSettings settings;

  // The walker's seeded model with the default prior (settings), or one carried from an
  // earlier session (its covariance widened by the between-sessions σ).
  void initialise(const StepModel& seed);
  void import_step_model(const StepModelEstimate& carried);
  void initialise_heading_offset(double offset_rad, double sigma_rad,
                                 double drift_sigma_rad_s = kNaN);
  // The caller's azimuth has no absolute reference (no compass): the first baseline sets it,
  // and the gyroscope's drift is the later ones' to find.
  void heading_unknown();

  // Every step, in order, as soon as it is decided.
  void on_step(const StepSample& s);
  // Every *accepted* fix (GnssScreener), in time order; it is used once DR has reached its time.
  void on_fix(const LocalFix& fix);

  // The current estimates: use them for the following steps.
  StepModel step_model() const;
  StepModelEstimate export_step_model() const;
  // o, at the first baseline's time, and ω (rad/s), with their σ.
  double heading_offset_rad() const { return heading_; }
  double heading_offset_sigma_rad() const;
  double heading_drift_rad_s() const { return drift_; }
  double heading_drift_sigma_rad_s() const;
  // What to add to the azimuth of a step at time t, and its σ.
  double heading_correction_rad(double t) const;
  double heading_correction_sigma_rad(double t) const;

  struct Counts {
    int length_updates = 0, heading_updates = 0;
    int length_outliers = 0, heading_outliers = 0;  // a pair failing either is not used
    int heading_resets = 0;  // the offset re-initialised by a run of agreeing outliers
    int turned = 0;          // baselines abandoned: a turn before one was long enough
    int abandoned = 0;       // baselines that never became good enough
  };
  Counts counts() const { return counts_; }

 private:
  // Sums from the start of the session; a baseline's sums are differences of two of these.
  struct Cumulative {
    double t = 0, e = 0, n = 0, path = 0;
    double sc = 0, ss = 0, sfc = 0, sfs = 0;  // Σ cos α, Σ sin α, Σ f cos α, Σ f sin α
    double var_d = 0;                         // Σ σ_d² of the single steps
    double d_t = 0;                           // Σ d t: the baseline's mean time
  };
  struct Endpoint {
    Cumulative dr;
    double e = 0, n = 0, var = 0;  // the averaged fix position, per-axis variance
  };
  struct Offset {
    double t, de, dn, h;
  };
  Cumulative dr_at(double t) const;
  void use_fix(const LocalFix& fix);
  bool observe(const Endpoint& a, const Endpoint& b);  // false: an outlier pair

  StepModel seed_{};
  double a_ = 0, b_ = 0, p_aa_ = 0, p_ab_ = 0, p_bb_ = 0;
  int observations_ = 0;
  double distance_m_ = 0;
  // (o, ω) and their covariance; t₀.
  double heading_ = 0, drift_ = 0, p_heading_ = 0, p_heading_drift_ = 0, p_drift_ = 0;
  double heading_t_ = kNaN, t_ref_ = kNaN;
  bool initialised_ = false, heading_initialised_ = false;

  struct Knot {  // one step: when it began and the sums at its end
    double start_t;
    Cumulative end;
  };
  Cumulative now_{};               // after the latest step
  Cumulative base_{};              // before the oldest knot
  std::vector<Knot> knots_;        // the last few steps, to place a fix between two of them
  std::vector<LocalFix> pending_;  // fixes later than the latest step
  std::vector<Offset> offsets_;    // the last few (fix − DR)
  bool have_anchor_ = false, have_candidate_ = false;
  double anchor_wait_t_ = kNaN;      // the first fix since the baseline was lost
  Endpoint anchor_{}, candidate_{};  // the baseline's start; its longest good end so far
  struct HeadingOutlier {
    double nu, var;  // the baseline's heading innovation, its observation variance
  };
  std::vector<HeadingOutlier> heading_run_;  // consecutive heading outliers
  bool heading_diverged(double nu, double var);
  Counts counts_{};
};

}  // namespace traverse::engine
