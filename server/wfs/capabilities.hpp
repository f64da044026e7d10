#pragma once
// GetCapabilities (2.0.0, 1.1.0, 1.0.0) and the stored-query operations' documents.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "db/feature_query.hpp"
#include "server/wfs/exception.hpp"

namespace traverse::server {

struct WfsTypeInfo {
  db::FeatureTable table = db::FeatureTable::steps;
  std::optional<std::array<double, 4>> extent;  // EPSG:4326 lon/lat, nullopt when empty
  std::vector<int> crs;                         // offered EPSG codes, 4326 first
};

// service_url: the public URL of /wfs (DCP hrefs; QGIS uses them for every later request).
std::string capabilities_xml(WfsVersion v, const std::string& service_url,
                             const std::vector<WfsTypeInfo>& types);
std::string list_stored_queries_xml(const std::vector<db::FeatureTable>& types);
// Throws WfsException(InvalidParameterValue) for an unknown id.
std::string describe_stored_queries_xml(const std::vector<std::string>& ids);

}  // namespace traverse::server
