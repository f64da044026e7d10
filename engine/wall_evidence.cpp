#include "engine/wall_evidence.hpp"

#include <cmath>
#include <numbers>

#include "engine/angle.hpp"
#include "engine/heading_filter.hpp"

namespace traverse::engine {

void WallEvidence::add(double azimuth_rad, double length_m) {
  c += length_m * std::cos(4 * azimuth_rad);
  s += length_m * std::sin(4 * azimuth_rad);
  straight_m += length_m;
}

void WallEvidence::merge(const WallEvidence& o) {
  c += o.c;
  s += o.s;
  straight_m += o.straight_m;
  sessions += o.sessions;
}

double WallEvidence::concentration() const {
  return straight_m > 0 ? std::hypot(c, s) / straight_m : 0.0;
}

double WallEvidence::azimuth_deg() const {
  const double g = std::fmod(std::atan2(s, c) / 4 / kDeg + 360.0, 90.0);
  return g < 0 ? g + 90.0 : g;
}

WallEvidence wall_evidence(const std::vector<Step>& steps, const WallEvidenceSettings& cfg) {
  WallEvidence ev;
  ev.sessions = 1;
  const int k = cfg.straight_steps;
  const int n = static_cast<int>(steps.size());
  for (int i = k; i + k < n; ++i) {
    const double a = steps[i].azimuth_deg * kDeg;
    bool straight = true;
    for (int j = i - k; j <= i + k && straight; ++j)
      straight = std::abs(wrap_pi(steps[j].azimuth_deg * kDeg - a)) <= cfg.straight_deg * kDeg;
    // Turning on the spot and standing walk along no corridor.
    const bool walking =
        steps[i].motion != MotionType::turning && steps[i].motion != MotionType::standing;
    if (straight && walking) ev.add(a, steps[i].length_m);
  }
  return ev;
}

std::optional<double> learnt_grid_azimuth_deg(const WallEvidence& pooled,
                                              const WallEvidenceSettings& cfg) {
  if (pooled.sessions < cfg.min_sessions || pooled.straight_m < cfg.min_straight_m ||
      pooled.concentration() < cfg.min_concentration)
    return std::nullopt;
  return pooled.azimuth_deg();
}

}  // namespace traverse::engine
