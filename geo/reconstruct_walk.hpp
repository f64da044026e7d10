#pragma once
// A recorded session to its walk on the Earth: the one sequence `traverse reconstruct` and the
// server's jobs share. The caller's overrides go into the session, the engine is configured
// from it (the walker's own step model, the building's grid given or learnt from the walls of
// earlier walks, the Earth's field where the walk is), the session is reconstructed, and its
// steps are placed in the output CRS.
#include <optional>
#include <stdexcept>
#include <string>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"

namespace traverse::geo {

struct WalkOptions {
  engine::Mode mode = engine::Mode::post;
  // What the caller knows better than the session: the walker, the compass's declination.
  std::optional<double> height_m, leg_length_m, declination_deg;
  std::optional<engine::StepModel> step_model;  // the walker's own (walker_step_model), else seeded
  std::optional<double> grid_azimuth_deg;       // the building's walls, read off a floor plan
  // Without a given grid, the walls of earlier walks in the building: their azimuth is the grid
  // when the evidence is strong enough (learnt_grid_azimuth_deg).
  const engine::WallEvidence* walls = nullptr;
  std::optional<double> storey_height_m;
  std::string crs;  // the output CRS, as place() takes it
};

struct PlacedWalk {
  engine::Reconstruction reconstruction;
  Placement placement;
  std::string field_note;  // what the Earth's field had to assume (resolve_earth_field)
};

// place() refused the output CRS: the caller's mistake, told apart from the engine's errors.
struct UnknownCrs : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// The overrides are written into `session`, which then describes the walk as reconstructed.
// Throws UnknownCrs for a CRS PROJ does not know.
PlacedWalk reconstruct_walk(engine::Session& session, const WalkOptions& options);

// A walker's own step model, length = a + b · frequency (learnt from an earlier session with
// GNSS), with the seeded model's scatter.
engine::StepModel walker_step_model(double a_m, double b_m_per_hz);

}  // namespace traverse::geo
