// The landing page and the conformance declaration of /ogc. QGIS needs `service-desc` and
// `data` on the landing page, and builds collection URLs as <data href>/<id>.
#include <nlohmann/json.hpp>

#include "server/ogc/oapif.hpp"

namespace traverse::server::oapif {
namespace {

using nlohmann::json;

json link(const std::string& href, const char* rel, const char* type, const char* title) {
  return {{"href", href}, {"rel", rel}, {"type", type}, {"title", title}};
}

}  // namespace

Response landing_page(const Context& c) {
  const std::string base = c.base_url + "/ogc";
  json j = {
      {"title", "Traverse feature service"},
      {"description",
       "Reconstructed walks (steps, trajectories), the GNSS fixes and the control points of "
       "the sessions stored on this Traverse server, as OGC API – Features."},
      {"links",
       json::array(
           {link(base, "self", "application/json", "This document"),
            link(base + "/api", "service-desc", kOpenApiType, "The API definition"),
            link(base + "/api", "service-doc", kOpenApiType, "The API documentation (OpenAPI)"),
            link(base + "/conformance", "conformance", "application/json",
                 "The conformance classes implemented"),
            link(base + "/collections", "data", "application/json", "The feature collections")})}};
  return json_response(200, j.dump());
}

Response conformance(const Context&) {
  const json j = {{"conformsTo",
                   {"http://www.opengis.net/spec/ogcapi-features-1/1.0/conf/core",
                    "http://www.opengis.net/spec/ogcapi-features-1/1.0/conf/geojson",
                    "http://www.opengis.net/spec/ogcapi-features-1/1.0/conf/oas30",
                    "http://www.opengis.net/spec/ogcapi-features-2/1.0/conf/crs"}}};
  return json_response(200, j.dump());
}

std::string query_string(const std::vector<std::pair<std::string, std::string>>& query) {
  std::string s;
  for (const auto& [k, v] : query) {
    s += s.empty() ? '?' : '&';
    s += url_encode(k);
    s += '=';
    s += url_encode(v);
  }
  return s;
}

}  // namespace traverse::server::oapif
