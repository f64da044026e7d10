#pragma once
// GET /api/v1/sessions/{id}/export?format=…[&crs=…]: a session's stored features (steps,
// trajectory, GNSS fixes, control points) as a file GIS tools open, written by GDAL/OGR from the
// GeoPackage store. GDAL stays inside export*.cpp.
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "server/context.hpp"
#include "server/http/http.hpp"

namespace traverse::server {

enum class ExportFormat { gpkg, gpx, kml, geojson, csv, fgb, shp };

// "gpkg", "gpx", … (exactly these, lower case); nullopt for anything else.
std::optional<ExportFormat> export_format_from(std::string_view name);
std::string_view export_format_name(ExportFormat f);
// "gpkg, gpx, kml, geojson, csv, fgb, shp": for the 400 naming what is known.
std::string export_format_list();
// Formats whose specification fixes WGS84 longitude/latitude (GPX, KML, RFC 7946 GeoJSON).
bool export_is_wgs84_only(ExportFormat f);

// A session id as the store makes them: exactly 32 lower-case hex characters. Checked before
// the id goes into an OGR SQL string.
bool is_session_id(std::string_view id);

struct ExportRequest {
  // What GDAL reads, read-only: the store's GeoPackage (DIR/traverse.gpkg), or its PostgreSQL
  // database (a postgresql:// URI).
  std::string source;
  std::string session_id;  // must satisfy is_session_id
  ExportFormat format = ExportFormat::gpkg;
  std::string crs;        // "" = EPSG:4326 as stored; anything PROJ knows; "UTM" = start's zone
  std::string temp_root;  // where the scratch directory goes ("" = the system temp directory)
};

struct ExportedFile {
  std::string bytes;
  std::string content_type;
  std::string file_name;  // "<session>.<ext>"
  std::string crs;        // what the coordinates are in, "UTM" resolved ("EPSG:4326" if none)
};

// A refused request (status 400: which parameter, what was expected) or a GDAL failure (500).
class ExportError : public std::runtime_error {
 public:
  ExportError(int status, const std::string& detail)
      : std::runtime_error(detail), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

// Writes the session's features in the format into a scratch directory, reads the file back
// and removes the directory. Thread-safe (each call opens its own datasets). Throws ExportError.
ExportedFile export_session(const ExportRequest& q);

// The route (auth: reader). `id` is the path segment after /sessions/.
Response handle_export(Context& c, Request& r, const std::string& id);

}  // namespace traverse::server
