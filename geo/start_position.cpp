#include "geo/start_position.hpp"

#include <cmath>

namespace traverse::geo {

bool places(double lat, double lon, double h_acc_m, double max_h_acc_m) {
  if (!std::isfinite(lat) || !std::isfinite(lon) || std::abs(lat) > 90 || std::abs(lon) > 180)
    return false;
  // An unbounded lookup (the declination varies over hundreds of km) takes any fix; a bounded one
  // needs the device to have said how good the fix is.
  return std::isinf(max_h_acc_m) || (std::isfinite(h_acc_m) && h_acc_m <= max_h_acc_m);
}

std::optional<StartPosition> start_position(const engine::Session& s, double max_h_acc_m) {
  std::optional<StartPosition> start;
  for (const auto& cp : s.control_points)
    if (places(cp.lat, cp.lon, 0.0) && (!start || cp.t < start->t))
      start = StartPosition{cp.lat, cp.lon, std::isfinite(cp.alt) ? cp.alt : 0.0, cp.t};
  if (start) return start;
  for (std::size_t i = 0; i < s.gnss.size(); ++i)
    if (places(s.gnss.lat[i], s.gnss.lon[i], s.gnss.h_acc_m[i], max_h_acc_m))
      return StartPosition{s.gnss.lat[i], s.gnss.lon[i],
                           std::isfinite(s.gnss.alt[i]) ? s.gnss.alt[i] : 0.0, s.gnss.t[i]};
  return std::nullopt;
}

}  // namespace traverse::geo
