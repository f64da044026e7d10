#include "api/walls_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "api/json_limits.hpp"
#include "api/parse_error.hpp"
#include "engine/angle.hpp"

namespace traverse::api {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& detail) {
  throw ParseError({0, "", field, std::nullopt}, detail);
}

double member(const nlohmann::json& walls, const char* name, double lo, double hi) {
  const auto it = walls.find(name);
  if (it == walls.end() || !it->is_number())
    fail(std::string("calibration.walls.") + name,
         "expected a number, found " +
             (it == walls.end() ? std::string("nothing") : json_excerpt(*it)));
  const double v = it->get<double>();
  if (!(v >= lo && v <= hi))
    fail(std::string("calibration.walls.") + name,
         "expected a number between " + nlohmann::json(lo).dump() + " and " +
             nlohmann::json(hi).dump() + ", found " + it->dump());
  return v;
}

// A GeoJSON object's "type": empty when absent. Any JSON may come in, so a "type" that is not a
// string is named, not left to the JSON library's exception.
std::string type_of(const nlohmann::json& object, const std::string& field) {
  const auto it = object.find("type");
  if (it == object.end()) return {};
  if (!it->is_string()) fail(field, "expected a string, found " + json_excerpt(*it));
  return it->get<std::string>();
}

}  // namespace

engine::WallEvidence walls_from_json(std::string_view text) {
  if (auto deep = json_too_deep(text)) throw std::move(*deep);
  const auto doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) fail("", "expected a JSON object");
  const nlohmann::json* props = &doc;
  if (type_of(doc, "type") == "FeatureCollection") {
    props = nullptr;
    if (const auto f = doc.find("features"); f != doc.end() && f->is_array())
      for (std::size_t i = 0; i < f->size(); ++i) {
        const auto& feature = (*f)[i];
        if (feature.is_object() && feature.contains("geometry") &&
            feature["geometry"].is_object() &&
            type_of(feature["geometry"], "features[" + std::to_string(i) + "].geometry.type") ==
                "LineString" &&
            feature.contains("properties") && feature["properties"].is_object())
          props = &feature["properties"];
      }
    if (!props) fail("features", "expected the walk's LineString, found none");
  }
  const auto cal = props->find("calibration");
  if (cal == props->end() || !cal->is_object())
    fail("calibration", "expected the summary's calibration object, found none");
  const auto walls = cal->find("walls");
  if (walls == cal->end() || !walls->is_object())
    fail("calibration.walls",
         "expected the walk's walls, found none (a walk reconstructed with a grid given has none)");
  const double g = member(*walls, "azimuth_deg", 0, 90);
  const double r = member(*walls, "concentration", 0, 1);
  const double m = member(*walls, "straight_m", 0, 1e7);
  engine::WallEvidence ev;
  ev.c = r * m * std::cos(4 * g * engine::kDeg);
  ev.s = r * m * std::sin(4 * g * engine::kDeg);
  ev.straight_m = m;
  ev.sessions = 1;
  return ev;
}

}  // namespace traverse::api
