#include "server/crs_offer.hpp"

#include <algorithm>
#include <stdexcept>

#include "base/ascii.hpp"
#include "geo/crs.hpp"
#include "server/wfs/crs.hpp"

namespace traverse::server {
namespace {

// "UTM" in any case: the zone of each feature type's extent centre.
bool is_utm(std::string_view entry) {
  return entry.size() == 3 && base::istarts_with(entry, "UTM");
}

}  // namespace

std::vector<std::string> default_wfs_crs() {
  return {"EPSG:4326", "EPSG:3857", "EPSG:2056", "UTM"};
}

std::vector<int> offered_crs(const std::vector<std::string>& configured,
                             const std::optional<std::array<double, 4>>& extent) {
  std::vector<int> out = {4326};
  for (const std::string& c : configured) {
    int code = 0;
    if (is_utm(c)) {
      if (!extent) continue;
      const double lat = ((*extent)[1] + (*extent)[3]) / 2, lon = ((*extent)[0] + (*extent)[2]) / 2;
      try {
        code = std::stoi(geo::utm_crs_for(lat, lon).substr(5));
      } catch (const std::exception&) {
        continue;
      }
    } else if (auto name = parse_crs_name(c)) {
      code = name->epsg;
    } else {
      continue;
    }
    if (std::find(out.begin(), out.end(), code) == out.end()) out.push_back(code);
  }
  return out;
}

void check_configured_crs(std::string_view entry) {
  if (is_utm(entry)) return;
  const auto name = parse_crs_name(entry);
  if (!name)
    throw std::invalid_argument("'" + std::string(entry) +
                                "' is not a CRS the WFS can name; expected EPSG:CODE (or its URN "
                                "or http://www.opengis.net/def/crs/EPSG/0/CODE form) or UTM");
  // What PROJ says of an unknown or a geocentric CRS is the reason.
  [[maybe_unused]] const CrsMapper known(name->epsg);
}

namespace oapif {
namespace {

std::vector<ServiceCrs> make_service_crs() {
  const std::string epsg = "http://www.opengis.net/def/crs/EPSG/0/";
  return {
      {"http://www.opengis.net/def/crs/OGC/1.3/CRS84", "OGC:CRS84", true, false},
      {epsg + "4326", "EPSG:4326", true, true},
      {epsg + "3857", "EPSG:3857", false, false},
      {epsg + "2056", "EPSG:2056", false, false},    // CH1903+ / LV95, E then N
      {epsg + "4258", "EPSG:4258", false, true},     // ETRS89: lat, lon
      {epsg + "25832", "EPSG:25832", false, false},  // ETRS89 / UTM 32N
      {epsg + "25833", "EPSG:25833", false, false},  // ETRS89 / UTM 33N
      {epsg + "2154", "EPSG:2154", false, false},    // RGF93 / Lambert-93
      {epsg + "27700", "EPSG:27700", false, false},  // OSGB 1936 / British National Grid
  };
}

}  // namespace

const std::vector<ServiceCrs>& service_crs() {
  static const std::vector<ServiceCrs> list = make_service_crs();
  return list;
}

const ServiceCrs& crs84() {
  return service_crs().front();
}

const ServiceCrs* find_service_crs(std::string_view uri_or_curie) {
  std::string uri(uri_or_curie);
  if (uri.starts_with("https://")) uri.erase(4, 1);
  // A safe CURIE: [EPSG:2056], [OGC:CRS84].
  if (uri.size() > 2 && uri.front() == '[' && uri.back() == ']') {
    const std::string curie = uri.substr(1, uri.size() - 2);
    if (curie == "OGC:CRS84")
      uri = crs84().uri;
    else if (curie.starts_with("EPSG:"))
      uri = "http://www.opengis.net/def/crs/EPSG/0/" + curie.substr(5);
  }
  for (const auto& crs : service_crs())
    if (crs.uri == uri) return &crs;
  return nullptr;
}

}  // namespace oapif

}  // namespace traverse::server
