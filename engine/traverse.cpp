#include "engine/traverse.hpp"

#include <cmath>

namespace traverse::engine {

void Traverse::add(const TraverseLeg& leg) {
  const double s = std::sin(leg.azimuth_rad), c = std::cos(leg.azimuth_rad);
  const double d = leg.length_m;
  const double vd = leg.sigma_length_m * leg.sigma_length_m;
  const double va = leg.sigma_azimuth_rad * leg.sigma_azimuth_rad;
  e += d * s;
  n += d * c;
  distance_m += d;
  var_e += s * s * vd + d * d * c * c * va;
  var_n += c * c * vd + d * d * s * s * va;
  cov_en += s * c * vd - d * d * s * c * va;
}

Traverse::Shift Traverse::update_position(double ze, double zn, double sigma_m) {
  const double r = sigma_m * sigma_m;
  const double p_e = relative_var_e(), p_n = relative_var_n(), p_c = relative_cov_en();
  // S = P + R, its inverse by the 2×2 formula.
  const double s_ee = p_e + r, s_nn = p_n + r, s_en = p_c;
  const double det = s_ee * s_nn - s_en * s_en;
  if (!(det > 0)) return {};
  const double i_ee = s_nn / det, i_nn = s_ee / det, i_en = -s_en / det;
  // K = P S⁻¹
  const double k_ee = p_e * i_ee + p_c * i_en, k_en = p_e * i_en + p_c * i_nn;
  const double k_ne = p_c * i_ee + p_n * i_en, k_nn = p_c * i_en + p_n * i_nn;
  const double ve = ze - e, vn = zn - n;
  const Shift shift{k_ee * ve + k_en * vn, k_ne * ve + k_nn * vn};
  e += shift.e_m;
  n += shift.n_m;
  // P = (I − K) P, symmetrised; the part behind the anchor is untouched.
  const double p_ee = (1 - k_ee) * p_e - k_en * p_c;
  const double p_nn = -k_ne * p_c + (1 - k_nn) * p_n;
  const double p_en = 0.5 * (((1 - k_ee) * p_c - k_en * p_n) + (-k_ne * p_e + (1 - k_nn) * p_c));
  var_e = base_var_e + p_ee;
  var_n = base_var_n + p_nn;
  cov_en = base_cov_en + p_en;
  return shift;
}

}  // namespace traverse::engine
