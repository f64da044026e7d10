#pragma once
// The reconstruction as GeoJSON (RFC 7946): one Point feature per step — and nothing else as a
// Point — plus one LineString of the whole walk (its start included) whose properties summarise
// the session and what was calibrated. Coordinates are lon/lat on WGS84 unless another CRS was
// asked for, in which case the (pre-RFC) "crs" member names it.
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"

namespace traverse::api {

struct TrajectoryInfo {
  const engine::Session* session = nullptr;  // metadata (ids, t0)
  const engine::EngineSummary* summary = nullptr;
  const std::vector<engine::Step>* steps = nullptr;
  const geo::Placement* placement = nullptr;
  engine::Mode mode = engine::Mode::post;
  // Every GNSS fix with its verdict (seed §5: rejected fixes are reported, not dropped), in the
  // LineString's properties: the only Points of the collection are the steps.
  const std::vector<engine::ScreenedFix>* fixes = nullptr;
};

std::string write_trajectory_geojson(const TrajectoryInfo& info);
// The LineString's properties alone, as one JSON object: the summary a store keeps beside the
// document without reading it back. The fixes are in it only when `info.fixes` is given.
std::string write_trajectory_summary(const TrajectoryInfo& info);

}  // namespace traverse::api
