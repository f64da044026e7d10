#pragma once
// calibration.walls (engine/wall_evidence.hpp) read back from what Traverse wrote: a trajectory
// GeoJSON (`traverse reconstruct`'s output, GET /sessions/{id}/trajectory) or a session summary
// (the trajectory's properties, as the store keeps them).
#include <string_view>

#include "engine/wall_evidence.hpp"

namespace traverse::api {

// The walls of one walk; throws ParseError naming what is missing or malformed (a walk written
// with a grid given has no walls).
engine::WallEvidence walls_from_json(std::string_view text);

}  // namespace traverse::api
