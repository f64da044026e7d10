#pragma once
// GeoPackage binary geometries (GeoPackage 1.2+ §2.1.3): the "GP" header with its envelope and
// SRS id, followed by ISO WKB, always little endian.
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace traverse::db {

inline constexpr int kWgs84SrsId = 4326;

// An x/y bounding box; empty until something is added.
struct Envelope {
  double min_x = std::numeric_limits<double>::infinity();
  double max_x = -std::numeric_limits<double>::infinity();
  double min_y = std::numeric_limits<double>::infinity();
  double max_y = -std::numeric_limits<double>::infinity();
  bool empty() const { return !(min_x <= max_x && min_y <= max_y); }
  void add(double x, double y);  // NaN coordinates are ignored
  void add(const Envelope& e);
};

std::string gpkg_point(double x, double y, int srs_id = kWgs84SrsId);
std::string gpkg_point_z(double x, double y, double z, int srs_id = kWgs84SrsId);
std::string gpkg_line_string_z(const std::vector<std::array<double, 3>>& points,
                               int srs_id = kWgs84SrsId);

// The envelope of a GeoPackage geometry blob, from its header or else from its WKB (any 2-D/Z/M
// simple feature type). nullopt when the blob is not a readable GeoPackage geometry; an empty
// envelope for an empty geometry.
std::optional<Envelope> gpkg_envelope(std::string_view blob);

// The coordinates of a GeoPackage geometry blob as x, y, z in WKB order (z = 0 for a 2-D
// geometry, M dropped), for any simple feature type. nullopt when the blob is not readable, no
// coordinates for an empty geometry.
std::optional<std::vector<std::array<double, 3>>> gpkg_coordinates(std::string_view blob);

// The same for plain (ISO or extended) WKB, as PostGIS's ST_AsBinary writes it.
std::optional<std::vector<std::array<double, 3>>> wkb_coordinates(std::string_view wkb);

}  // namespace traverse::db
