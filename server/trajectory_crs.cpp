#include "server/trajectory_crs.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "geo/crs.hpp"
#include "geo/georeference.hpp"

namespace traverse::server {

std::string trajectory_in_crs(std::string_view geojson_4326, const std::string& crs) {
  using json = nlohmann::ordered_json;
  const std::string name = geo::request_crs(crs);  // before PROJ reads anything of it
  json doc = json::parse(geojson_4326);
  double lat0 = 0, lon0 = 0;
  bool have_ref = false;
  for (const auto& f : doc["features"]) {
    const auto& g = f["geometry"];
    if (g["type"] == "Point") {
      lon0 = g["coordinates"][0].get<double>();
      lat0 = g["coordinates"][1].get<double>();
      have_ref = true;
      break;
    }
  }
  if (!have_ref) throw std::invalid_argument("the trajectory has no georeferenced step to project");
  const geo::CrsTransform t(name, lat0, lon0);
  const bool projected = !t.is_geographic();
  auto project = [&](json& c) {
    const geo::Xy xy = t.forward(c[1].get<double>(), c[0].get<double>());
    c[0] = xy.x;
    c[1] = xy.y;
  };
  for (auto& f : doc["features"]) {
    auto& g = f["geometry"];
    if (g["type"] == "Point") {
      const double lon = g["coordinates"][0].get<double>(), lat = g["coordinates"][1].get<double>();
      project(g["coordinates"]);
      if (!projected) continue;
      auto& p = f["properties"];
      const double gamma = t.meridian_convergence_deg(lat, lon);
      for (const char* az : {"azimuth_deg", "compass_azimuth_deg", "gyro_azimuth_deg"})
        if (p.contains(az) && p[az].is_number())
          p[az] = std::fmod(p[az].get<double>() - gamma + 360.0, 360.0);
      if (p.contains("sigma_e_m") && p["sigma_e_m"].is_number()) {
        double se = p["sigma_e_m"], sn = p["sigma_n_m"], rho = p["rho_en"];
        geo::to_grid_axes(se, sn, rho, gamma);
        p["sigma_e_m"] = se;
        p["sigma_n_m"] = sn;
        p["rho_en"] = rho;
      }
    } else if (g["type"] == "LineString") {
      for (auto& c : g["coordinates"]) project(c);
      f["properties"]["crs"] = t.definition();
    }
  }
  const int epsg = t.epsg_code();
  json named = {
      {"type", "name"},
      {"properties",
       {{"name", epsg > 0 ? "urn:ogc:def:crs:EPSG::" + std::to_string(epsg) : t.definition()},
        {"description", t.name()}}}};
  json out = json::object();
  out["type"] = "FeatureCollection";
  out["crs"] = named;
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (it.key() != "type" && it.key() != "crs") out[it.key()] = it.value();
  return out.dump();
}

}  // namespace traverse::server
