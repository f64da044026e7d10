// World Magnetic Model synthesis (NOAA/BGS WMM technical reports, 2015–2025): the main field is
// minus the gradient of a degree-12 spherical-harmonic potential whose Gauss coefficients g, h
// drift linearly with the secular variation ġ, ḣ. The compass (paper §3) measures magnetic
// azimuth; the declination computed here turns it into true azimuth.
#include "geo/wmm_synthesis.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace traverse::geo {
namespace {

constexpr int kDegree = kWmmDegree;
constexpr int kTerms = (kDegree + 1) * (kDegree + 2) / 2;
constexpr double kReferenceRadius = 6371200.0;  // a: the WMM's geomagnetic reference sphere, m

// WGS84 ellipsoid, on which WMM positions are given.
constexpr double kSemiMajor = 6378137.0;
constexpr double kFlattening = 1.0 / 298.257223563;
constexpr double kEccentricity2 = kFlattening * (2.0 - kFlattening);

// Closer to the geographic pole than this (≈ 6 µm) the east component is the limit approaching
// the pole along the meridian of the given longitude, which is how a declination is defined there.
constexpr double kMinSinColatitude = 1e-12;

constexpr double degrees(double rad) {
  return rad * 180.0 / std::numbers::pi;
}
constexpr double radians(double deg) {
  return deg * std::numbers::pi / 180.0;
}
constexpr int index(int n, int m) {
  return n * (n + 1) / 2 + m;
}

// Geocentric spherical coordinates of a geodetic position (the longitude is the same in both).
struct Spherical {
  double radius_m;
  double latitude_rad;  // φ', geocentric latitude
};

Spherical spherical_from_geodetic(double lat_rad, double height_m) {
  const double sin_lat = std::sin(lat_rad);
  const double prime_vertical = kSemiMajor / std::sqrt(1.0 - kEccentricity2 * sin_lat * sin_lat);
  const double p = (prime_vertical + height_m) * std::cos(lat_rad);
  const double z = (prime_vertical * (1.0 - kEccentricity2) + height_m) * sin_lat;
  return {std::hypot(p, z), std::atan2(z, p)};
}

// Schmidt semi-normalised associated Legendre functions P_n^m(cos θ) and their derivatives
// dP_n^m/dθ, θ the geocentric colatitude: along the diagonal n = m, then upwards in n.
struct Legendre {
  std::array<double, kTerms> p{};
  std::array<double, kTerms> dp{};

  Legendre(double cos_theta, double sin_theta) {
    p[0] = 1.0;
    dp[0] = 0.0;
    for (int n = 1; n <= kDegree; ++n) {
      // P_1^1 = sin θ, P_n^n = sqrt((2n − 1)/2n) sin θ P_{n−1}^{n−1}: the Schmidt factor of
      // order 0 differs from the others, hence the special first step.
      const double k = n == 1 ? 1.0 : std::sqrt((2.0 * n - 1.0) / (2.0 * n));
      const int diagonal = index(n - 1, n - 1);
      p[index(n, n)] = k * sin_theta * p[diagonal];
      dp[index(n, n)] = k * (sin_theta * dp[diagonal] + cos_theta * p[diagonal]);
      for (int m = 0; m < n; ++m) {
        // P_n^m = [(2n − 1) cos θ P_{n−1}^m − sqrt((n − 1)² − m²) P_{n−2}^m] / sqrt(n² − m²)
        const bool has_second = n >= m + 2;
        const double a = 2.0 * n - 1.0;
        const double b = has_second ? std::sqrt((n - 1.0) * (n - 1.0) - double(m) * m) : 0.0;
        const double c = std::sqrt(double(n) * n - double(m) * m);
        const double p1 = p[index(n - 1, m)], dp1 = dp[index(n - 1, m)];
        const double p2 = has_second ? p[index(n - 2, m)] : 0.0;
        const double dp2 = has_second ? dp[index(n - 2, m)] : 0.0;
        p[index(n, m)] = (a * cos_theta * p1 - b * p2) / c;
        dp[index(n, m)] = (a * (cos_theta * dp1 - sin_theta * p1) - b * dp2) / c;
      }
    }
  }
};

[[noreturn]] void reject(const char* what, double value, const char* expected) {
  std::ostringstream message;
  message << "wmm: " << what << " must be " << expected << ", got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

MagneticField wmm_synthesis(const WmmCoefficients& model, double lat_deg, double lon_deg,
                            double height_m, double decimal_year) {
  if (!(lat_deg >= -90.0 && lat_deg <= 90.0)) reject("latitude (deg)", lat_deg, "in [-90, 90]");
  if (!std::isfinite(lon_deg)) reject("longitude (deg)", lon_deg, "finite");
  // The WMM is specified from 1 km below the ellipsoid to 850 km above it; the expansion is
  // still sound far beyond (down to the core, out to the magnetosphere), so only nonsense is
  // refused.
  if (!(height_m > -1e6 && height_m < 1e8)) reject("height (m)", height_m, "in (-1e6, 1e8)");
  if (!std::isfinite(decimal_year)) reject("decimal year", decimal_year, "finite");
  if (model.count < kTerms) {
    throw std::invalid_argument(std::string("wmm: model ") + model.name + " has " +
                                std::to_string(model.count) + " coefficients, degree " +
                                std::to_string(kDegree) + " needs " + std::to_string(kTerms));
  }
  const double dt = decimal_year - model.epoch;  // g(t) = g(t0) + (t − t0) ġ(t0), same for h

  const double lat = radians(lat_deg), lon = radians(lon_deg);
  const Spherical s = spherical_from_geodetic(lat, height_m);
  const double cos_theta = std::sin(s.latitude_rad);
  const double sin_theta = std::max(std::cos(s.latitude_rad), kMinSinColatitude);
  const Legendre legendre(cos_theta, sin_theta);

  std::array<double, kDegree + 1> cos_ml{}, sin_ml{};
  for (int m = 0; m <= kDegree; ++m) {
    cos_ml[m] = std::cos(m * lon);
    sin_ml[m] = std::sin(m * lon);
  }

  // With V = a Σ_n (a/r)^(n+1) Σ_m (g cos mλ + h sin mλ) P_n^m(sin φ') and B = −∇V, the
  // geocentric components are X' = −(1/r) ∂V/∂φ' (north), Y' = −(1/(r cos φ')) ∂V/∂λ (east),
  // Z' = ∂V/∂r (down).
  double north = 0, east = 0, down = 0;
  const double a_over_r = kReferenceRadius / s.radius_m;
  double radial = a_over_r * a_over_r;  // (a/r)^(n+2), here for n = 0
  for (int n = 1; n <= kDegree; ++n) {
    radial *= a_over_r;
    for (int m = 0; m <= n; ++m) {
      const int i = index(n, m);
      const double g = model.g[i] + dt * model.g_dot[i];
      const double h = model.h[i] + dt * model.h_dot[i];
      const double in_phase = g * cos_ml[m] + h * sin_ml[m];
      north += radial * in_phase * legendre.dp[i];  // ∂/∂φ' = −∂/∂θ
      east += radial * m * (g * sin_ml[m] - h * cos_ml[m]) * legendre.p[i] / sin_theta;
      down -= radial * (n + 1) * in_phase * legendre.p[i];
    }
  }

  // Back to the geodetic frame: a rotation about east by the difference of latitudes φ' − φ.
  const double psi = s.latitude_rad - lat;
  MagneticField field;
  field.north_nt = north * std::cos(psi) - down * std::sin(psi);
  field.east_nt = east;
  field.down_nt = north * std::sin(psi) + down * std::cos(psi);
  field.horizontal_nt = std::hypot(field.north_nt, field.east_nt);
  field.total_nt = std::hypot(field.horizontal_nt, field.down_nt);
  field.declination_deg = degrees(std::atan2(field.east_nt, field.north_nt));
  field.inclination_deg = degrees(std::atan2(field.down_nt, field.horizontal_nt));
  field.model = model.name;
  return field;
}

}  // namespace traverse::geo
