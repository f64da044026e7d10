#pragma once
// The stored trajectory document (EPSG:4326) in another CRS, as `traverse reconstruct --crs`
// writes it: coordinates projected with PROJ, step azimuths and error ellipses turned to grid
// north by the meridian convergence, and the (pre-RFC 7946) "crs" member naming the CRS.
#include <string>
#include <string_view>

namespace traverse::server {

// crs: as a request names it (geo::request_crs: a CRS of PROJ's database, or "UTM", the zone of
// the walk's start). Throws std::invalid_argument naming the CRS when it is not one of those.
std::string trajectory_in_crs(std::string_view geojson_4326, const std::string& crs);

}  // namespace traverse::server
