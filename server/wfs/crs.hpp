#pragma once
// CRS names as WFS clients write them, their axis order, and coordinates between the stored
// EPSG:4326 and the CRS a request asks for (SRSNAME, BBOX).
//   "EPSG:4326", "http://www.opengis.net/gml/srs/epsg.xml#4326": x/y (longitude first);
//   "urn:ogc:def:crs:EPSG::4326", "urn:x-ogc:def:crs:EPSG:4326",
//   "http://www.opengis.net/def/crs/EPSG/0/4326": the EPSG axis order (latitude first for 4326;
//   easting first for 3857 and 2056, northing first for e.g. 31466);
//   "CRS:84", "urn:ogc:def:crs:OGC:1.3:CRS84", "…/def/crs/OGC/1.3/CRS84": EPSG:4326, lon/lat.
// Which CRSs are offered is server/crs_offer.hpp's.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/feature_query.hpp"

namespace traverse::server {

struct CrsName {
  int epsg = 4326;
  bool northing_first = false;  // the first coordinate is latitude / northing
};

// nullopt when the text is no CRS name of these forms.
std::optional<CrsName> parse_crs_name(std::string_view text);
// Whether the EPSG definition of the CRS lists northing (latitude) first (asks PROJ; cached).
bool epsg_northing_first(int epsg);
std::string crs_urn(int epsg);  // "urn:ogc:def:crs:EPSG::<code>"

// EPSG:4326 (lon, lat) to a CRS and back; identity for 4326.
class CrsMapper {
 public:
  explicit CrsMapper(int epsg);  // throws std::invalid_argument when PROJ does not know it
  ~CrsMapper();
  CrsMapper(CrsMapper&&) noexcept;
  CrsMapper& operator=(CrsMapper&&) noexcept;

  int epsg() const { return epsg_; }
  bool geographic() const { return geographic_; }
  // lon/lat → easting/northing (or lon/lat), in that order.
  std::array<double, 2> forward(double lon, double lat) const;
  // easting/northing (or lon/lat) → lon/lat.
  std::array<double, 2> to_wgs84(double x, double y) const;
  // A box in the CRS (min x, min y, max x, max y in easting/northing order) as the store's filter
  // on `column`. In a geographic CRS, the EPSG:4326 box. In a projected one, the box's outline in
  // lon/lat (its edges densified, as they curve there): the lon/lat box around a projected one
  // holds features outside it, 17 m beyond a 1 km box turned by 1° of grid convergence.
  // Throws std::invalid_argument when a corner or edge cannot be expressed in lon/lat.
  db::Filter box_filter(const std::array<double, 4>& box, const std::string& column) const;

 private:
  struct Impl;
  int epsg_;
  bool geographic_ = true;
  std::unique_ptr<Impl> impl_;
};

// BBOX=a,b,c,d[,crs]: the four numbers in the CRS's axis order (see above) as the store's filter
// on `column` (CrsMapper::box_filter). `offered` are the EPSG codes accepted. Throws
// WfsException(InvalidParameterValue, locator).
db::Filter bbox_filter(const std::array<double, 4>& numbers, const CrsName& crs,
                       const std::vector<int>& offered, const std::string& locator,
                       const std::string& column);

}  // namespace traverse::server
