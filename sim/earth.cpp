#include "sim/earth.hpp"

#include <cmath>

#include "sim/rotation.hpp"

namespace traverse::sim {

namespace {
constexpr double kA = 6378137.0;            // WGS84 semi-major axis, m
constexpr double kF = 1.0 / 298.257223563;  // flattening
constexpr double kE2 = kF * (2.0 - kF);     // first eccentricity squared
}  // namespace

EarthField field_from_angles(double declination_deg, double inclination_deg, double total_nt) {
  const double horizontal = total_nt * std::cos(inclination_deg * kDegree);
  return {horizontal * std::cos(declination_deg * kDegree),
          horizontal * std::sin(declination_deg * kDegree),
          total_nt * std::sin(inclination_deg * kDegree)};
}

EarthField default_field() {
  return field_from_angles(2.9, 63.5, 47500.0);
}

double normal_gravity(double lat_deg, double height_m) {
  const double s2 = std::pow(std::sin(lat_deg * kDegree), 2);
  const double surface = 9.7803253359 * (1.0 + 0.00193185265241 * s2) / std::sqrt(1.0 - kE2 * s2);
  return surface - 3.086e-6 * height_m;
}

double isa_pressure_hpa(double height_m) {
  return 1013.25 * std::pow(1.0 - 2.25577e-5 * height_m, 5.25588);
}

std::array<double, 3> LocalFrame::to_geodetic(double e_m, double n_m, double height_m) const {
  const double lat = lat0_deg * kDegree, lon = lon0_deg * kDegree;
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  const double nu = kA / std::sqrt(1.0 - kE2 * sl * sl);
  // Origin and the tangent-plane point in ECEF.
  const double x0 = (nu + h0_m) * cl * co, y0 = (nu + h0_m) * cl * so;
  const double z0 = (nu * (1.0 - kE2) + h0_m) * sl;
  const double x = x0 - so * e_m - sl * co * n_m;
  const double y = y0 + co * e_m - sl * so * n_m;
  const double z = z0 + cl * n_m;
  // ECEF to geodetic by fixed-point iteration on latitude (converges to 1e-12 rad in a few steps
  // this close to the surface).
  const double p = std::hypot(x, y);
  double phi = std::atan2(z, p * (1.0 - kE2));
  for (int i = 0; i < 6; ++i) {
    const double s = std::sin(phi);
    const double nu_i = kA / std::sqrt(1.0 - kE2 * s * s);
    const double h = p / std::cos(phi) - nu_i;
    phi = std::atan2(z, p * (1.0 - kE2 * nu_i / (nu_i + h)));
  }
  // The point on the ellipsoid below (x, y, z) keeps that latitude and longitude; its height is
  // what the caller asks for.
  return {phi / kDegree, std::atan2(y, x) / kDegree, h0_m + height_m};
}

}  // namespace traverse::sim
