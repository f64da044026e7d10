// The generated OpenAPI document of /ogc declares what /items accepts (QGIS and GDAL read it).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "server/ogc/oapif.hpp"
#include "server/ogc/params.hpp"

namespace traverse::server::oapif {
namespace {

using nlohmann::json;

const json& document() {
  static const json doc = json::parse(openapi_json("https://gis.example.org/traverse"));
  return doc;
}

const json* parameter(const json& params, const std::string& name) {
  for (const auto& p : params)
    if (p.at("name") == name) return &p;
  return nullptr;
}

TEST(OapifOpenApi, ServerUrlAndCorePaths) {
  const json& doc = document();
  EXPECT_EQ(doc.at("openapi").get<std::string>().substr(0, 2), "3.");
  EXPECT_EQ(doc.at("servers").at(0).at("url"), "https://gis.example.org/traverse/ogc");
  for (const char* path : {"/", "/conformance", "/api", "/collections"})
    EXPECT_TRUE(doc.at("paths").contains(path)) << path;
}

TEST(OapifOpenApi, EveryItemsPathDeclaresLimitAndTheFilters) {
  const json& paths = document().at("paths");
  for (const auto& col : collections()) {
    const std::string path = "/collections/" + std::string(col.id) + "/items";
    ASSERT_TRUE(paths.contains(path)) << path;
    const json& params = paths.at(path).at("get").at("parameters");
    const json* limit = parameter(params, "limit");
    ASSERT_NE(limit, nullptr) << path;
    EXPECT_EQ(limit->at("schema").at("default"), kDefaultLimit);
    EXPECT_EQ(limit->at("schema").at("maximum"), kMaxLimit);
    EXPECT_EQ(limit->at("schema").at("minimum"), 1);
    for (const char* name : {"offset", "bbox", "bbox-crs", "crs", "f", "session_id"})
      EXPECT_NE(parameter(params, name), nullptr) << path << " " << name;
    // datetime only where the features have a time.
    const bool timed = !db::feature_schema(col.table).time_column.empty();
    EXPECT_EQ(parameter(params, "datetime") != nullptr, timed) << path;
    // Each name once, and every property filter is one /items accepts.
    std::set<std::string> names;
    for (const auto& p : params) EXPECT_TRUE(names.insert(p.at("name")).second) << p.at("name");
    for (const auto& name : queryable_columns(col.table)) EXPECT_TRUE(names.count(name)) << name;
    const json& crs = parameter(params, "crs")->at("schema").at("enum");
    EXPECT_EQ(crs.at(0), crs84().uri);
    EXPECT_EQ(crs.size(), service_crs().size());
    EXPECT_TRUE(paths.contains(path + "/{featureId}")) << path;
  }
}

TEST(OapifOpenApi, QueryablesAreTheTextIntegerAndBooleanColumns) {
  const auto steps = queryable_columns(db::FeatureTable::steps);
  EXPECT_NE(std::find(steps.begin(), steps.end(), "session_id"), steps.end());
  EXPECT_NE(std::find(steps.begin(), steps.end(), "motion"), steps.end());
  EXPECT_EQ(std::find(steps.begin(), steps.end(), "length_m"), steps.end());  // real
  EXPECT_EQ(std::find(steps.begin(), steps.end(), "time"), steps.end());      // datetime
}

}  // namespace
}  // namespace traverse::server::oapif
