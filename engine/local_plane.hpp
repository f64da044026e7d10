#pragma once
// Known points and fixes near the walk, in metres east and north of a reference point: the
// WGS84 radii of curvature there (meridian M, prime vertical N) scale the latitude and longitude
// differences. Within a few kilometres this agrees with the exact local tangent plane (geo/)
// to millimetres, which is all the engine needs to screen fixes and adjust the traverse; the
// output is still placed by PROJ.
#include <cmath>
#include <numbers>

namespace traverse::engine {

struct LocalPlane {
  double lat0_deg = 0, lon0_deg = 0;
  double m_per_deg_lat = 0, m_per_deg_lon = 0;

  LocalPlane() = default;
  LocalPlane(double lat0_deg_, double lon0_deg_) : lat0_deg(lat0_deg_), lon0_deg(lon0_deg_) {
    constexpr double a = 6378137.0, e2 = 6.69437999014e-3;
    const double phi = lat0_deg * std::numbers::pi / 180.0;
    const double w = std::sqrt(1 - e2 * std::sin(phi) * std::sin(phi));
    const double meridian = a * (1 - e2) / (w * w * w), prime = a / w;
    m_per_deg_lat = meridian * std::numbers::pi / 180.0;
    m_per_deg_lon = prime * std::cos(phi) * std::numbers::pi / 180.0;
  }
  double east(double lon_deg) const { return (lon_deg - lon0_deg) * m_per_deg_lon; }
  double north(double lat_deg) const { return (lat_deg - lat0_deg) * m_per_deg_lat; }
};

}  // namespace traverse::engine
