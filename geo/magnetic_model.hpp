#pragma once
// The Earth's main magnetic field from the World Magnetic Model (WMM2015v2, WMM2020, WMM2025,
// the model whose validity covers the date is chosen; outside every span, the nearest).
#include <string>

namespace traverse::geo {

struct MagneticField {
  double north_nt = 0, east_nt = 0, down_nt = 0;  // X, Y, Z in the local geodetic frame
  double declination_deg = 0;                     // D: magnetic north east of true north
  double inclination_deg = 0;                     // I: dip, positive downwards
  double horizontal_nt = 0, total_nt = 0;         // H, F
  std::string model;                              // e.g. "WMM-2025"
};

// lat/lon in degrees (WGS84), height above the ellipsoid in metres, date as a decimal year.
MagneticField wmm_field(double lat_deg, double lon_deg, double height_m, double decimal_year);

// Decimal year of a UTC instant given in seconds since 1970; it throws outside has_decimal_year.
double decimal_year(double unix_seconds);
// ±1e11 s: some three thousand years either side of 1970, more than any recording needs.
inline bool has_decimal_year(double unix_seconds) {
  return unix_seconds > -1e11 && unix_seconds < 1e11;
}

// The years the models answer for: their own five-year spans, and a decade either side
// extrapolated with their secular variation. Far beyond, the linear extrapolation is no longer
// the Earth's field (a session dated 1970 by a reset clock, or 2262 by a wrong one).
struct YearSpan {
  double first = 0, last = 0;
};
YearSpan wmm_reach();
bool wmm_reaches(double unix_seconds);

}  // namespace traverse::geo
