#pragma once
// The CRSs each feature service offers, in one place: the WFS (server/wfs/), OGC API – Features
// (server/ogc/) and the options that configure the WFS's (server/options.hpp).
//
// They differ because the two standards ask for an offer of different shapes:
// - WFS 1.0–2.0 names its CRSs per feature type in the capabilities (DefaultCRS, OtherCRS), by
//   EPSG code in any of the name forms of wfs/crs.hpp, each form with its own axis order. So
//   the offer is the operator's (--wfs-crs): the local grid of the site, and "UTM", which is
//   resolved per type to the zone of its extent's centre.
// - OGC API – Features Part 2 names its CRSs by URI, each with the axis order its definition
//   declares, and the OpenAPI document declares them once for every collection (the enum of
//   the crs and bbox-crs parameters, ogc/openapi.cpp): a fixed list, the same for every
//   collection, so no "UTM" that depends on the data, and no setting.
// Both store and default to lon/lat on WGS 84 (EPSG:4326, CRS84); neither list may change
// order, as clients take the first as the default.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace traverse::server {

// --- WFS ---

// The --wfs-crs entries when none is configured (kServeHelp names them too).
std::vector<std::string> default_wfs_crs();

// The CRSs a feature type offers: 4326 first, then the configured ones ("UTM" resolved with the
// centre of the type's extent, skipped when there is none), duplicates and unknown ones dropped.
std::vector<int> offered_crs(const std::vector<std::string>& configured,
                             const std::optional<std::array<double, 4>>& extent);

// A configured entry as offered_crs reads it: "UTM", or a CRS name of the forms of wfs/crs.hpp
// that PROJ knows as a geographic or projected CRS. Throws std::invalid_argument saying why
// not, so that no entry (--wfs-crs) is dropped without a word.
void check_configured_crs(std::string_view entry);

// --- OGC API – Features ---

namespace oapif {

// A CRS the service offers: its URI, what PROJ calls it, and the order of its axes.
struct ServiceCrs {
  std::string uri;         // http://www.opengis.net/def/crs/…
  std::string proj;        // "OGC:CRS84", "EPSG:2056"
  bool wgs84 = false;      // CRS84 or EPSG:4326: no projection needed
  bool lat_first = false;  // the CRS declares latitude (or northing) first
};
// CRS84 first (the default and the storage CRS), then EPSG:4326, 3857, 2056 and the others.
const std::vector<ServiceCrs>& service_crs();
const ServiceCrs& crs84();
// The offered CRS of a URI (http or https, EPSG/0/n or OGC/1.3/CRS84) or safe CURIE
// ("[EPSG:2056]", "[OGC:CRS84]"); nullptr when none is (ogc/params.hpp's crs_from_uri says so).
const ServiceCrs* find_service_crs(std::string_view uri_or_curie);

}  // namespace oapif

}  // namespace traverse::server
