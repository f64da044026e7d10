#pragma once
// OGC API – Features at /ogc: what the oapif_*.cpp files share. The entry point,
// handle_oapif, is declared in server/context.hpp; the resources answer already authorised
// requests (ogc/routes.cpp checks the token) and may throw ParamError (→ 400).
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "db/feature_query.hpp"
#include "server/context.hpp"

namespace traverse::server::oapif {

// The collections: one per feature table, named as the table.
struct Collection {
  db::FeatureTable table;
  std::string_view id, title, description;
};
const std::vector<Collection>& collections();
const Collection* find_collection(std::string_view id);

// The columns a client may filter on with "name=value" (/items?session_id=…): the text,
// integer and boolean ones (equality on reals and times is left to bbox/datetime).
std::vector<std::string> queryable_columns(db::FeatureTable t);

// "?k=v&…" of the pairs (empty when none), percent-encoded.
std::string query_string(const std::vector<std::pair<std::string, std::string>>& query);

// Responses.
Response landing_page(const Context& c);
Response conformance(const Context& c);
Response openapi_document(const Context& c);
Response collection_list(const Context& c);
Response collection_page(const Context& c, const Collection& col);
Response items_page(const Context& c, const Request& r, const Collection& col);
Response item_page(const Context& c, const Request& r, const Collection& col, std::string_view fid);

// The OpenAPI text, built once per base URL.
std::string openapi_json(const std::string& base_url);

inline constexpr const char* kGeoJson = "application/geo+json";
inline constexpr const char* kOpenApiType = "application/vnd.oai.openapi+json;version=3.0";

}  // namespace traverse::server::oapif
