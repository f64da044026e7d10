#pragma once
// The walls of the building a session starts in, learnt from the sessions already stored there
// (engine/wall_evidence.hpp): each finished session keeps its walls' evidence in its summary
// (calibration.walls); a new session starting within `radius_m` of where stored ones went
// pools theirs. A floor plan's azimuth, when the surveyor gives one, always wins.
#include <string>

#include "db/catalogue.hpp"
#include "engine/wall_evidence.hpp"

namespace traverse::server {

// How well a session's start must be known to look its building up: the first control point, or
// a GNSS fix reported within this (geo::start_position).
constexpr double kBuildingStartAccuracyM = 30.0;

// The pooled evidence of the finished sessions (other than `session_id`) whose extent comes
// within `radius_m` of (lat, lon).
engine::WallEvidence walls_near(const db::Catalogue& catalogue, double lat, double lon,
                                const std::string& session_id, double radius_m = 100.0);

}  // namespace traverse::server
