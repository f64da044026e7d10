#pragma once
// Adjustment of the traverse between known points (seed §1, §5: "the two start and end points
// that need known coordinates will be either survey points or GPS fixes"). In post-processing
// the whole walk is there, so its misclosure at each known point is distributed along the path by
// weighted least squares, as a surveyor adjusts a traverse.
//
// Model. Unknowns: the summits x_0 (the start, before step 0) … x_n (after step n−1). Observations:
// per step i its length d_i (σ_d) and azimuth α_i (σ_α), d_i = |x_{i+1} − x_i|,
// α_i = atan2(ΔE, ΔN); per known point its coordinates, isotropic σ. Solved by Gauss–Newton on
// the (d, α) parameterisation: each iteration linearises step i at the current summits, which in
// displacement space is an observation of x_{i+1} − x_i with covariance J diag(σ_d², σ_α²) Jᵀ
// (+ a small isotropic floor), J the Jacobian of (d sin α, d cos α) w.r.t. (d, α) — the seed's
// propagation law. So lengths and azimuths are weighted separately: a step with a large σ_α
// takes more of a transverse correction, one with a large σ_d more of a longitudinal one.
//
// The normal matrix is block tridiagonal (2×2 blocks along the chain of summits); it is factored
// by block elimination in O(n), and the exact 2×2 diagonal blocks of its inverse (the posterior
// covariances) come from the backward recursion of the same factor — no n×n matrix is formed.
#include <vector>

#include "engine/step.hpp"

namespace traverse::engine {

// A point of the walk with known coordinates (a survey point, a GPS fix).
struct KnownPoint {
  int after_step = -1;  // the summit after this step; −1 for the start, before step 0
  double e_m = 0, n_m = 0;
  double sigma_m = 0;  // isotropic; 0 = hard constraint (held to sigma_known_floor_m)
};

struct AdjustmentSettings {
  // σ = 0 would make the normal matrix singular or infinitely stiff; these floors keep a
  // "perfect" observation very stiff but finite. 0.1 mm holds a hard known point far below any
  // step's uncertainty (centimetres) while the 2×2 blocks stay well conditioned in double.
  double sigma_known_floor_m = 1e-4;
  double sigma_length_floor_m = 1e-3;     // 1 mm
  double sigma_azimuth_floor_rad = 1e-4;  // 0.006°
  double displacement_floor_m = 1e-4;     // isotropic, added to every step's 2×2 covariance
  int max_iterations = 20;
  double tolerance_m = 1e-9;  // converged when no summit moves more than this in an iteration
};

struct AdjustmentResult {
  // Summits, n + 1 entries: [0] is the start, [k + 1] the position after step k. The covariance
  // is the a posteriori one with σ0 = 1 (scale by variance_factor for the empirical one).
  std::vector<double> e, n, var_e, var_n, cov_en;
  // Steps, n entries, recomputed from the adjusted summits; the azimuth stays on the branch of
  // the observed one (no jump from 359.9° to −0.1°).
  std::vector<double> length_m, azimuth_rad;
  // Known points, in the order given: adjusted minus known.
  std::vector<double> residual_e_m, residual_n_m, residual_m;
  double chi_square = 0;       // weighted sum of squared residuals at the solution
  int redundancy = 0;          // observations − unknowns = 2·(known points) − 2
  double variance_factor = 1;  // chi_square / redundancy; 1 (a priori) when redundancy is 0
  int iterations = 0;          // Gauss–Newton iterations run (0: nothing to adjust)
};

// Adjusts the walk `steps` (in order; their length, azimuth and σ are the observations — their
// e_m/n_m are not read) that starts at (e0, n0) to the `known` points. Without a known point at
// after_step = −1 the start is free and follows the others; without any known point the start is
// held at (e0, n0). With one known point nothing is redundant: the traverse is only translated
// onto it (and with the start at (e0, n0) returned exactly as observed).
// Throws std::invalid_argument for an after_step outside [−1, n − 1] or a negative or non-finite σ.
AdjustmentResult adjust_traverse(const std::vector<Step>& steps, double e0, double n0,
                                 const std::vector<KnownPoint>& known,
                                 const AdjustmentSettings& settings = {});

// Writes the adjusted summits, covariances, lengths and azimuths back into the steps they came
// from (steps[k] takes summit k + 1). σ_d and σ_α stay: they describe the observations.
void apply_adjustment(std::vector<Step>& steps, const AdjustmentResult& result);
// Only the summits and their covariances: each step keeps its observed length and azimuth, as a
// surveyor reports observations beside adjusted coordinates (with frequent GNSS fixes the
// adjusted legs carry the fixes' noise, the observations do not).
void apply_adjusted_summits(std::vector<Step>& steps, const AdjustmentResult& result);

}  // namespace traverse::engine
