#pragma once
// Spherical-harmonic coefficients of the World Magnetic Model (nT, nT/year), generated at
// configure time from the public-domain data in the npm package `geomagnetism`.
namespace traverse::geo {

struct WmmCoefficients {
  const char* name;
  double epoch;  // decimal year the main-field coefficients refer to
  int count;     // entries in each array, indexed n*(n+1)/2 + m
  const double* g;
  const double* h;
  const double* g_dot;
  const double* h_dot;
};

extern const WmmCoefficients kWmmModels[];
extern const int kWmmModelCount;

}  // namespace traverse::geo
