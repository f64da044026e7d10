#pragma once
// The World Magnetic Model's field synthesis for one given coefficient set, without choosing the
// model: wmm_field() picks the set for the date, tests feed others (e.g. the original WMM2015).
#include "geo/magnetic_model.hpp"
#include "geo/wmm_coefficients.hpp"

namespace traverse::geo {

// Degree of the expansion; a model needs (degree + 1)(degree + 2)/2 coefficients of each kind.
inline constexpr int kWmmDegree = 12;

// lat/lon in degrees (WGS84), height above the ellipsoid in metres, date as a decimal year
// (the secular variation is extrapolated linearly from the model's epoch, whatever the date).
// Throws std::invalid_argument naming the argument that is out of range or not finite.
MagneticField wmm_synthesis(const WmmCoefficients& model, double lat_deg, double lon_deg,
                            double height_m, double decimal_year);

}  // namespace traverse::geo
