#pragma once
// The Earth the walker is on: main magnetic field, normal gravity, standard atmosphere, and the
// local tangent plane (east, north, up) at the traverse origin.
#include <array>

namespace traverse::sim {

// The Earth's main field at the site in the local geodetic frame, nanotesla. The caller fills it,
// e.g. from traverse::geo::wmm_field(lat0, lon0, h0, decimal_year(t0)).
struct EarthField {
  double north_nt = 0, east_nt = 0, down_nt = 0;
};

// Field from declination D, inclination I and total intensity F (the WMM's D, I, F).
EarthField field_from_angles(double declination_deg, double inclination_deg, double total_nt);

// The default for tests: Lausanne, June 2026, D ≈ +2.9°, I ≈ 63.5°, F ≈ 47.5 µT (WMM2025).
EarthField default_field();

// Normal gravity (Somigliana, WGS84) with the free-air gradient, m/s².
double normal_gravity(double lat_deg, double height_m);

// ICAO standard atmosphere: pressure at a height above sea level, hPa.
double isa_pressure_hpa(double height_m);

// The tangent plane at an origin on the WGS84 ellipsoid; exact (through ECEF), not a flat-earth
// approximation, so that it agrees with a topocentric conversion to centimetres over kilometres.
struct LocalFrame {
  double lat0_deg = 0, lon0_deg = 0, h0_m = 0;

  // Geodetic latitude, longitude (degrees) and ellipsoidal height of the point (e, n) of the
  // tangent plane projected on the ellipsoid surface, raised by height_m above h0.
  std::array<double, 3> to_geodetic(double e_m, double n_m, double height_m) const;
};

}  // namespace traverse::sim
