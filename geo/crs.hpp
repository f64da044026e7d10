#pragma once
// From WGS84 latitude/longitude to the coordinate reference system a survey is delivered in:
// anything PROJ knows ("EPSG:2056", "EPSG:32632", "OGC:CRS84", WKT, a PROJ string), or "UTM",
// the UTM zone of a reference point. Axes are always x = easting (or longitude), y = northing
// (or latitude), whatever order the CRS itself declares.
#include <memory>
#include <string>
#include <string_view>

namespace traverse::geo {

struct Xy {
  double x = 0, y = 0;
};

struct LatLon {
  double lat_deg = 0, lon_deg = 0;
};

// The WGS84 / UTM CRS of the 6° zone holding the point: "EPSG:326zz" north of the equator (the
// equator included), "EPSG:327zz" south. Zones are the plain 6° bands of the EPSG definitions
// (no Norway/Svalbard exceptions); longitudes are taken modulo 360.
// Throws std::invalid_argument for a latitude outside [-90, 90] or a non-finite longitude.
std::string utm_crs_for(double lat_deg, double lon_deg);

// A CRS a request names (an HTTP parameter, not the operator's command line), checked before
// PROJ reads it: only CRSs PROJ resolves from its own database, of the Earth. Accepted: "UTM"
// (any case), AUTH:CODE ("EPSG:2056", "OGC:CRS84"), its URN ("urn:ogc:def:crs:EPSG::2056") and
// its URI ("http://www.opengis.net/def/crs/EPSG/0/2056"). PROJ strings, WKT and PROJJSON are
// refused unread: they can name files for PROJ to open (+init=/etc/passwd, +nadgrids=, a grid in
// a WKT BOUNDCRS), and PROJ's answer would tell whether the file exists. Returns the CRS as
// "AUTH:CODE" (or "UTM"); throws std::invalid_argument, in one shape whatever the text names.
std::string request_crs(std::string_view text);

class CrsTransform {
 public:
  // Throws std::invalid_argument naming the CRS string and what PROJ said when PROJ does not
  // know it, when it is not a geographic or projected (possibly compound) CRS, or when it is
  // "UTM" (which needs a reference point: use the other constructor).
  explicit CrsTransform(std::string_view crs);
  // As above; "UTM" (any case) means utm_crs_for(ref_lat_deg, ref_lon_deg).
  CrsTransform(std::string_view crs, double ref_lat_deg, double ref_lon_deg);
  ~CrsTransform();
  CrsTransform(CrsTransform&&) noexcept;
  CrsTransform& operator=(CrsTransform&&) noexcept;
  CrsTransform(const CrsTransform&) = delete;
  CrsTransform& operator=(const CrsTransform&) = delete;

  // WGS84 (EPSG:4326, on the ellipsoid) to the CRS. Throws std::invalid_argument for an invalid
  // latitude/longitude or a point PROJ cannot transform. One object must not be used by two
  // threads at once; distinct objects may (each owns its PROJ context).
  Xy forward(double lat_deg, double lon_deg) const;
  // The inverse of forward: x = easting (or longitude), y = northing (or latitude) in the CRS back
  // to WGS84. Throws std::invalid_argument for non-finite input or a point PROJ cannot invert
  // (e.g. outside the projection's domain).
  LatLon inverse(double x, double y) const;

  bool is_geographic() const;
  std::string name() const;        // PROJ's name of the CRS, e.g. "CH1903+ / LV95"
  std::string definition() const;  // what was given, with "UTM" resolved, e.g. "EPSG:32632"
  int epsg_code() const;           // the EPSG code of the CRS, 0 when it has none
  std::string wkt() const;         // OGC WKT 1 as GDAL writes it (GeoPackage's srs definition)

  // Meridian convergence γ at the point: the angle from true north to grid north, in degrees,
  // positive when grid north lies clockwise (east) of true north. Hence for any direction
  //   grid_azimuth = true_azimuth − γ.
  // In UTM, γ ≈ (λ − λ0) sin φ: positive east of the central meridian in the north. Zero for a
  // geographic CRS, whose "grid" north is true north. True north is WGS84's: on another datum
  // the turn of its meridian by the datum shift (≈ 1e-3° for OSGB36) is included. The relation
  // is exact for conformal projections on WGS84; a datum shift through a grid (e.g. BETA2007
  // for DHDN) may bend directions other than north by ~1e-3°, and a non-conformal projection
  // (Web Mercator on the ellipsoid) keeps it for north only.
  double meridian_convergence_deg(double lat_deg, double lon_deg) const;

 private:
  struct Projection;
  std::unique_ptr<Projection> projection_;
};

}  // namespace traverse::geo
