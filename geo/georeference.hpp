#pragma once
// Ties the engine's traverse to the Earth: the traverse coordinates (east/north of its start) are
// shifted so that the anchor (a control point or the first trusted GNSS fix) sits at its known
// position in the local tangent plane there, then taken to WGS84 and to the output CRS. The
// covariances become relative to the anchor (plus its own σ), and azimuths are turned from true
// to grid north by the meridian convergence when the output CRS is projected.
#include <optional>
#include <string>
#include <vector>

#include "engine/engine.hpp"

namespace traverse::geo {

struct PlacedPoint {
  double lat = 0, lon = 0, h = 0;  // WGS84 (NaN lat/lon when not georeferenced)
  double x = 0, y = 0;             // output CRS: easting/longitude, northing/latitude
  double sigma_e_m = 0, sigma_n_m = 0, rho_en = 0;
  double azimuth_deg = 0;  // of the step, in the output CRS's north
};

struct Placement {
  bool georeferenced = false;  // false: x/y are metres in the local frame of the start
  std::string crs;             // "EPSG:4326" (RFC 7946 lon/lat), or the CRS asked for
  std::string crs_name;
  int epsg = 0;
  PlacedPoint start;  // the traverse start (first step's origin)
  std::vector<PlacedPoint> steps;
};

// `crs` empty means WGS84 lon/lat. "UTM" is the UTM zone of the anchor.
// Throws std::invalid_argument for a CRS PROJ does not know.
Placement place(const std::vector<engine::Step>& steps, const engine::Anchor& anchor,
                const std::string& crs);
// An error ellipse given on east/north (σe, σn, ρ) expressed on the axes of a projected CRS whose
// grid north is γ (meridian convergence, degrees) from true north, as place() does.
void to_grid_axes(double& sigma_e_m, double& sigma_n_m, double& rho_en, double gamma_deg);

}  // namespace traverse::geo

namespace traverse::geo {

// The Earth's field at a place and instant (World Magnetic Model), as the engine takes it.
struct EarthField {
  double declination_deg = 0, strength_ut = 0, dip_deg = 0;
};
// None for an instant outside the models' reach (geo::wmm_reach), or a height no walk has
// (validate() refuses those in a session; a live fix is not validated first).
std::optional<EarthField> earth_field_at(double lat_deg, double lon_deg, double height_m,
                                         double unix_time);

// Fills the configuration's Earth field (declination, strength, dip) from the World Magnetic
// Model at the session's start_position() and date.
// Returns a note for the log when something had to be assumed or was left out, empty otherwise.
std::string resolve_earth_field(const engine::Session& session, engine::EngineConfig& config);

}  // namespace traverse::geo
