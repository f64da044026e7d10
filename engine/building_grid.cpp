#include "engine/building_grid.hpp"

#include <cmath>
#include <numbers>

#include "engine/angle.hpp"
#include "engine/heading_filter.hpp"

namespace traverse::engine {

namespace {
constexpr double kQuarter = std::numbers::pi / 2;
}  // namespace

bool StraightWalk::update(double psi_g, int steps, double tolerance_rad) {
  for (int i = kMax - 1; i > 0; --i) psi[i] = psi[i - 1];
  psi[0] = psi_g;
  if (count < kMax) ++count;
  if (steps >= kMax - 1) steps = kMax - 2;
  if (count <= steps + 1) return false;
  // Stride means (two steps): the body swings left and right of the walking direction at
  // alternate steps.
  const double now = 0.5 * (psi[0] + psi[1]);
  for (int i = 1; i <= steps; ++i)
    if (std::abs(0.5 * (psi[i] + psi[i + 1]) - now) > tolerance_rad) return false;
  return true;
}

void BuildingGrid::set_azimuth(double rad) {
  double g = std::fmod(rad, kQuarter);
  azimuth_rad = g < 0 ? g + kQuarter : g;
  known_ = true;
}

std::optional<double> BuildingGrid::snap(double azimuth) const {
  if (!known_) return std::nullopt;
  const double k = std::round((azimuth - azimuth_rad) / kQuarter);
  const double nearest = azimuth_rad + k * kQuarter;
  if (std::abs(wrap_pi(azimuth - nearest)) > settings.capture_deg * kDeg) return std::nullopt;
  return nearest;
}

}  // namespace traverse::engine
