#include "sim/heading_profile.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace traverse::sim {

HeadingProfile::HeadingProfile(std::vector<HeadingKnot> knots) : knots_(std::move(knots)) {
  for (std::size_t i = 1; i < knots_.size(); ++i)
    if (!(knots_[i].t > knots_[i - 1].t))
      throw std::logic_error("heading knot " + std::to_string(i) + " at t=" +
                             std::to_string(knots_[i].t) + " s is not after the previous one");
  for (std::size_t i = 0; i < knots_.size(); ++i) {
    if (!std::isnan(knots_[i].rate_rad_s)) continue;
    const std::size_t lo = i == 0 ? 0 : i - 1, hi = std::min(i + 1, knots_.size() - 1);
    knots_[i].rate_rad_s = hi == lo ? 0.0
                                    : (knots_[hi].azimuth_rad - knots_[lo].azimuth_rad) /
                                          (knots_[hi].t - knots_[lo].t);
  }
}

std::size_t HeadingProfile::segment(double t) const {
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t,
                                   [](double v, const HeadingKnot& k) { return v < k.t; });
  return static_cast<std::size_t>(it - knots_.begin()) - 1;
}

double HeadingProfile::azimuth(double t) const {
  if (knots_.empty()) return 0;
  if (t <= knots_.front().t) return knots_.front().azimuth_rad;
  if (t >= knots_.back().t) return knots_.back().azimuth_rad;
  const HeadingKnot& a = knots_[segment(t)];
  const HeadingKnot& b = *(&a + 1);
  const double h = b.t - a.t, s = (t - a.t) / h;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * a.azimuth_rad + (s3 - 2 * s2 + s) * h * a.rate_rad_s +
         (-2 * s3 + 3 * s2) * b.azimuth_rad + (s3 - s2) * h * b.rate_rad_s;
}

double HeadingProfile::rate(double t) const {
  if (knots_.size() < 2 || t <= knots_.front().t || t >= knots_.back().t) return 0;
  const HeadingKnot& a = knots_[segment(t)];
  const HeadingKnot& b = *(&a + 1);
  const double h = b.t - a.t, s = (t - a.t) / h;
  const double s2 = s * s;
  return ((6 * s2 - 6 * s) * a.azimuth_rad + (6 * s - 6 * s2) * b.azimuth_rad) / h +
         (3 * s2 - 4 * s + 1) * a.rate_rad_s + (3 * s2 - 2 * s) * b.rate_rad_s;
}

}  // namespace traverse::sim
