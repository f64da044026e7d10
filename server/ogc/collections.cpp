// /ogc/collections and /ogc/collections/{id}: one collection per feature table, with the extent
// of what is stored now and the CRSs the items can be asked in.
#include <nlohmann/json.hpp>

#include "server/ogc/oapif.hpp"
#include "server/ogc/params.hpp"

namespace traverse::server::oapif {
namespace {

using nlohmann::json;

json collection_json(const Context& c, const Collection& col) {
  const std::string self = c.base_url + "/ogc/collections/" + std::string(col.id);
  const db::FeatureReader& reader = c.store.features();
  json crs = json::array();
  for (const auto& s : service_crs()) crs.push_back(s.uri);
  json j = {{"id", col.id},
            {"title", col.title},
            {"description", col.description},
            {"itemType", "feature"},
            {"crs", crs},
            {"storageCrs", crs84().uri},
            {"links", json::array({{{"href", self},
                                    {"rel", "self"},
                                    {"type", "application/json"},
                                    {"title", "This collection"}},
                                   {{"href", self + "/items"},
                                    {"rel", "items"},
                                    {"type", kGeoJson},
                                    {"title", std::string(col.title) + " as GeoJSON"}}})}};
  json extent = json::object();
  if (const auto box = reader.extent(col.table))
    extent["spatial"] = {{"bbox", json::array({*box})}, {"crs", crs84().uri}};
  if (const auto times = reader.time_extent(col.table))
    extent["temporal"] = {{"interval", json::array({{(*times)[0], (*times)[1]}})},
                          {"trs", "http://www.opengis.net/def/uom/ISO-8601/0/Gregorian"}};
  if (!extent.empty()) j["extent"] = extent;
  return j;
}

}  // namespace

const std::vector<Collection>& collections() {
  static const std::vector<Collection> list = {
      {db::FeatureTable::steps, "steps", "Steps",
       "One point per detected step of every reconstructed walk (height as Z): time, length, "
       "cadence, azimuth and its source, motion type, error ellipse, vertical mode, floor, and "
       "the datum of the height (relative to the walk's start, or above the WGS84 ellipsoid)."},
      {db::FeatureTable::trajectories, "trajectories", "Trajectories",
       "The whole walk of each session as a line (height as Z), with its device, subject, "
       "times, distance, number of steps, duration, mode (realtime or post) and quality."},
      {db::FeatureTable::gnss_fixes, "gnss_fixes", "GNSS fixes",
       "The phone's GNSS fixes of each session with their accuracy and the screening verdict "
       "(accepted or the reason not)."},
      {db::FeatureTable::control_points, "control_points", "Control points",
       "Known points passed during each session, with their accuracy, floor and height."}};
  return list;
}

const Collection* find_collection(std::string_view id) {
  for (const auto& col : collections())
    if (col.id == id) return &col;
  return nullptr;
}

std::vector<std::string> queryable_columns(db::FeatureTable t) {
  std::vector<std::string> names;
  for (const auto& column : db::feature_schema(t).columns) {
    using T = db::FeatureColumn::Type;
    if (column.type == T::text || column.type == T::integer || column.type == T::boolean)
      names.push_back(column.name);
  }
  return names;
}

Response collection_list(const Context& c) {
  const std::string self = c.base_url + "/ogc/collections";
  json list = json::array();
  for (const auto& col : collections()) list.push_back(collection_json(c, col));
  json crs = json::array();
  for (const auto& s : service_crs()) crs.push_back(s.uri);
  const json j = {{"links", json::array({{{"href", self},
                                          {"rel", "self"},
                                          {"type", "application/json"},
                                          {"title", "The feature collections"}}})},
                  {"crs", crs},
                  {"collections", list}};
  return json_response(200, j.dump());
}

Response collection_page(const Context& c, const Collection& col) {
  return json_response(200, collection_json(c, col).dump());
}

}  // namespace traverse::server::oapif
