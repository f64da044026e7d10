#pragma once
// The walk as a geodetic traverse (seed §5): each step is a leg of length d_i at azimuth α_i,
//   E_i = E_{i-1} + d_i sin α_i,   N_i = N_{i-1} + d_i cos α_i,
// and the variance–covariance propagation law carries a full 2×2 covariance per summit so that
// error ellipses can be drawn. Nothing is added while no step is detected: a walker standing still
// neither moves nor grows uncertain.

namespace traverse::engine {

struct TraverseLeg {
  double length_m, sigma_length_m;
  double azimuth_rad, sigma_azimuth_rad;
};

struct Traverse {
  double e = 0, n = 0;  // metres east and north of the traverse start
  double var_e = 0, var_n = 0, cov_en = 0;
  double distance_m = 0;
  // The covariance the traverse had reached when it was tied to the ground (its anchor): the
  // steps before the anchor are behind it, so what they contributed says nothing of where the
  // walk is now relative to the anchor. var − base is that relative covariance; the stored
  // summits keep the cumulative one, from which the anchor's is subtracted when they are placed.
  double base_var_e = 0, base_var_n = 0, base_cov_en = 0;

  // Adds one leg; the Jacobian of (ΔE, ΔN) w.r.t. (d, α) is [[sin α, d cos α], [cos α, −d sin α]],
  // so J diag(σd², σα²) Jᵀ gives the seed's two variances and also the E–N covariance.
  void add(const TraverseLeg& leg);

  // A measurement of the current summit (a GNSS fix, a control point passed), isotropic σ:
  // the Kalman update x += K (z − x), P = (I − K) P with K = P (P + σ²I)⁻¹, P the covariance
  // relative to the anchor. The summit moves by no more than the two covariances support.
  // Returns the shift (east, north).
  struct Shift {
    double e_m = 0, n_m = 0;
  };
  Shift update_position(double e_m, double n_m, double sigma_m);

  // Ties the traverse to its anchor here: from now on its uncertainty counts from this summit.
  void tie_to_anchor() {
    base_var_e = var_e;
    base_var_n = var_n;
    base_cov_en = cov_en;
  }
  double relative_var_e() const { return var_e - base_var_e; }
  double relative_var_n() const { return var_n - base_var_n; }
  double relative_cov_en() const { return cov_en - base_cov_en; }

  // The current summit into a record that carries one (a step, an anchor).
  template <class Summit>
  void store(Summit& s) const {
    s.e_m = e;
    s.n_m = n;
    s.var_e = var_e;
    s.var_n = var_n;
    s.cov_en = cov_en;
  }
};

}  // namespace traverse::engine
