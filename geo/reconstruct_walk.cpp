// In geo/ because this is the lowest layer that sees both the engine and the georeferencing:
// the engine itself stays free of geodesy, and cli/ and server/ both link geo.
#include "geo/reconstruct_walk.hpp"

namespace traverse::geo {

PlacedWalk reconstruct_walk(engine::Session& session, const WalkOptions& o) {
  if (o.declination_deg) session.calibration.declination_deg = *o.declination_deg;
  if (o.height_m) session.subject.height_m = *o.height_m;
  if (o.leg_length_m) session.subject.leg_length_m = *o.leg_length_m;

  engine::EngineConfig config = config_for(session);
  config.step_model = o.step_model;
  config.grid_azimuth_deg = o.grid_azimuth_deg;
  if (!config.grid_azimuth_deg && o.walls) {
    config.grid_azimuth_deg = learnt_grid_azimuth_deg(*o.walls);
    if (config.grid_azimuth_deg) config.grid_learnt_sessions = o.walls->sessions;
  }
  config.storey_height_m = o.storey_height_m;

  PlacedWalk walk;
  walk.field_note = resolve_earth_field(session, config);
  walk.reconstruction = reconstruct(session, config, o.mode);
  const engine::Reconstruction& r = walk.reconstruction;
  try {
    walk.placement = place(r.steps, r.summary.anchor, o.crs);
  } catch (const std::invalid_argument& e) {
    throw UnknownCrs(e.what());
  }
  return walk;
}

engine::StepModel walker_step_model(double a_m, double b_m_per_hz) {
  engine::StepModel m =
      engine::seed_step_model(engine::kNaN, engine::kNaN);  // keeps the seeded scatter
  m.a_m = a_m;
  m.b_m_per_hz = b_m_per_hz;
  return m;
}

}  // namespace traverse::geo
