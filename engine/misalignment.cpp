#include "engine/misalignment.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::engine {

void MisalignmentEstimator::add(double f, double r, double dt) {
  if (!(dt > 0) || dt > 0.5) return;
  const double k = dt / (settings.memory_s + dt);
  s_ff += k * (f * f - s_ff);
  s_rr += k * (r * r - s_rr);
  s_fr += k * (f * r - s_fr);
  walking_s += dt;
}

std::optional<double> MisalignmentEstimator::estimate_rad() const {
  if (walking_s < settings.min_walking_s || s_ff + s_rr <= 0) return std::nullopt;
  // Principal axis of [[s_ff, s_fr], [s_fr, s_rr]]: θ = ½ atan2(2 s_fr, s_ff − s_rr), measured
  // from forward towards right, i.e. clockwise seen from above like an azimuth.
  return 0.5 * std::atan2(2 * s_fr, s_ff - s_rr);
}

double MisalignmentEstimator::axis_ratio() const {
  const double mean = 0.5 * (s_ff + s_rr);
  const double d = std::sqrt(0.25 * (s_ff - s_rr) * (s_ff - s_rr) + s_fr * s_fr);
  const double minor = mean - d;
  return minor > 0 ? (mean + d) / minor : 1e9;
}

bool MisalignmentEstimator::usable() const {
  return estimate_rad().has_value() && axis_ratio() >= settings.usable_ratio;
}

bool MisalignmentEstimator::confident() const {
  return estimate_rad().has_value() && axis_ratio() >= settings.confident_ratio;
}

}  // namespace traverse::engine
