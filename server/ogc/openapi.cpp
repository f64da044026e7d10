// /ogc/api: the OpenAPI 3.0 definition of the feature service, generated from the collections
// and their schemas so that it declares exactly the parameters /items accepts. Parameters are
// written inline in every path (clients differ in how far they follow $ref); QGIS and GDAL size
// their pages from limit's `default` and `maximum`.
#include <mutex>
#include <nlohmann/json.hpp>

#include "server/ogc/oapif.hpp"
#include "server/ogc/params.hpp"

namespace traverse::server::oapif {
namespace {

using nlohmann::json;

json query_param(const char* name, const char* description, json schema) {
  return {{"name", name},    {"in", "query"},    {"description", description}, {"required", false},
          {"style", "form"}, {"explode", false}, {"schema", std::move(schema)}};
}

json crs_schema() {
  json uris = json::array();
  for (const auto& s : service_crs()) uris.push_back(s.uri);
  return {{"type", "string"}, {"format", "uri"}, {"enum", uris}, {"default", crs84().uri}};
}

json f_param() {
  return query_param("f", "The encoding of the response: JSON (GeoJSON for features) only.",
                     {{"type", "string"}, {"enum", {"json"}}, {"default", "json"}});
}

json column_schema(const db::FeatureColumn& col) {
  using T = db::FeatureColumn::Type;
  switch (col.type) {
    case T::integer:
      return {{"type", "integer"}};
    case T::real:
      return {{"type", "number"}};
    case T::boolean:
      return {{"type", "boolean"}};
    case T::datetime:
      return {{"type", "string"}, {"format", "date-time"}};
    case T::text:
      break;
  }
  if (!col.values.empty()) return {{"type", "string"}, {"enum", col.values}};
  return {{"type", "string"}};
}

json items_params(const Collection& col) {
  json p = json::array(
      {query_param("limit",
                   "The number of features per page at most (larger values are clamped to the "
                   "maximum); follow the `next` links for the rest.",
                   {{"type", "integer"},
                    {"minimum", 1},
                    {"maximum", kMaxLimit},
                    {"default", kDefaultLimit}}),
       query_param("offset", "The number of features skipped (the `next` links carry it).",
                   {{"type", "integer"}, {"minimum", 0}, {"default", 0}}),
       query_param(
           "bbox",
           "Only features whose geometry's envelope intersects the box minx,miny,maxx,"
           "maxy (or with heights minx,miny,minz,maxx,maxy,maxz) in bbox-crs.",
           {{"type", "array"}, {"minItems", 4}, {"maxItems", 6}, {"items", {{"type", "number"}}}}),
       query_param("bbox-crs", "The CRS of bbox (CRS84 by default).", crs_schema()),
       query_param("crs", "The CRS of the returned geometries (CRS84 by default).", crs_schema())});
  const auto& schema = db::feature_schema(col.table);
  if (!schema.time_column.empty())
    p.push_back(query_param(
        "datetime",
        "Only features whose time lies at the instant or within the interval (RFC 3339; "
        "intervals a/b, ../b, a/..; dates mean whole UTC days).",
        {{"type", "string"}}));
  p.push_back(f_param());
  for (const auto& name : queryable_columns(col.table))
    for (const auto& column : schema.columns)
      if (column.name == name)
        p.push_back({{"name", name},
                     {"in", "query"},
                     {"description", "Only features whose " + name + " equals the value."},
                     {"required", false},
                     {"style", "form"},
                     {"explode", false},
                     {"schema", column_schema(column)}});
  return p;
}

json response(const char* description, const char* type) {
  return {{"description", description}, {"content", {{type, {{"schema", {{"type", "object"}}}}}}}};
}

json problem_response(const char* description) {
  return response(description, "application/problem+json");
}

json get(const char* summary, const char* operation, json params, const char* type) {
  return {{"get",
           {{"summary", summary},
            {"operationId", operation},
            {"parameters", std::move(params)},
            {"responses",
             {{"200", response("The resource", type)},
              {"400", problem_response("A parameter is invalid (the detail names it)")},
              {"401", problem_response("A reader token is needed (HTTP Basic, any user name)")},
              {"404", problem_response("No such resource")}}}}}};
}

json feature_properties(const Collection& col) {
  json props = json::object();
  for (const auto& column : db::feature_schema(col.table).columns)
    props[column.name] = column_schema(column);
  return props;
}

std::string build(const std::string& base_url) {
  json paths = json::object();
  paths["/"] = get("Landing page", "getLandingPage", json::array({f_param()}), "application/json");
  paths["/conformance"] = get("Conformance classes", "getConformanceDeclaration",
                              json::array({f_param()}), "application/json");
  paths["/api"] = get("This API definition", "getApi", json::array({f_param()}), kOpenApiType);
  paths["/collections"] = get("The feature collections", "getCollections", json::array({f_param()}),
                              "application/json");
  for (const auto& col : collections()) {
    const std::string id(col.id);
    const std::string path = "/collections/" + id;
    paths[path] = get(("The collection " + id).c_str(), ("describe_" + id).c_str(),
                      json::array({f_param()}), "application/json");
    paths[path + "/items"] =
        get(("The features of " + id).c_str(), ("get_" + id).c_str(), items_params(col), kGeoJson);
    json item_params = json::array({{{"name", "featureId"},
                                     {"in", "path"},
                                     {"required", true},
                                     {"description", "The feature's id (fid)"},
                                     {"schema", {{"type", "integer"}}}},
                                    query_param("crs", "The CRS of the geometry.", crs_schema()),
                                    f_param()});
    paths[path + "/items/{featureId}"] =
        get(("One feature of " + id).c_str(), ("get_" + id + "_feature").c_str(),
            std::move(item_params), kGeoJson);
  }
  json schemas = json::object();
  for (const auto& col : collections())
    schemas[std::string(col.id) + "_properties"] = {{"type", "object"},
                                                    {"properties", feature_properties(col)}};
  const json doc = {
      {"openapi", "3.0.3"},
      {"info",
       {{"title", "Traverse feature service"},
        {"version", "1.0.0"},
        {"description",
         "OGC API – Features (Part 1 core, GeoJSON, OpenAPI 3.0; Part 2 CRS) over the walks "
         "stored on this Traverse server."}}},
      {"servers", json::array({{{"url", base_url + "/ogc"}}})},
      {"paths", paths},
      {"components",
       {{"schemas", schemas},
        {"securitySchemes", {{"basic", {{"type", "http"}, {"scheme", "basic"}}}}}}}};
  return doc.dump();
}

}  // namespace

std::string openapi_json(const std::string& base_url) {
  // Built once: the document only depends on the base URL and the schemas.
  static std::mutex mutex;
  static std::string cached_base, cached;
  std::lock_guard lock(mutex);
  if (cached.empty() || cached_base != base_url) {
    cached = build(base_url);
    cached_base = base_url;
  }
  return cached;
}

Response openapi_document(const Context& c) {
  Response r = json_response(200, openapi_json(c.base_url));
  r.content_type = kOpenApiType;
  return r;
}

}  // namespace traverse::server::oapif
