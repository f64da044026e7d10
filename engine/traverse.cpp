#include "engine/traverse.hpp"

#include <cmath>

namespace traverse {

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

}  // namespace traverse
