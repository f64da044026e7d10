// The one reconstruction pipeline `traverse reconstruct` and the server's jobs share: the same
// walk as the sequence spelt out, the caller's overrides reaching the engine, the building's grid
// given or learnt from earlier walks, and an unknown CRS told apart from the engine's errors.
#include <gtest/gtest.h>

#include <stdexcept>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "geo/reconstruct_walk.hpp"
#include "sim/simulator.hpp"

namespace {

using traverse::engine::Mode;
using traverse::engine::Session;
using traverse::geo::reconstruct_walk;
using traverse::geo::WalkOptions;

Session loop(std::uint64_t seed) {
  traverse::sim::ScenarioOptions o;
  o.seed = seed;
  return traverse::sim::simulate("loop", o).session;
}

TEST(ReconstructWalk, IsTheSequenceSpeltOut) {
  for (const Mode mode : {Mode::realtime, Mode::post}) {
    Session s = loop(1);
    auto config = traverse::engine::config_for(s);
    const std::string note = traverse::geo::resolve_earth_field(s, config);
    const auto r = traverse::engine::reconstruct(s, config, mode);
    const auto placement = traverse::geo::place(r.steps, r.summary.anchor, "UTM");

    WalkOptions o;
    o.mode = mode;
    o.crs = "UTM";
    const auto walk = reconstruct_walk(s, o);
    EXPECT_EQ(walk.field_note, note);
    EXPECT_EQ(walk.placement.crs, placement.crs);
    ASSERT_EQ(walk.reconstruction.steps.size(), r.steps.size());
    ASSERT_EQ(walk.placement.steps.size(), placement.steps.size());
    for (std::size_t i = 0; i < r.steps.size(); ++i) {
      EXPECT_EQ(walk.reconstruction.steps[i].azimuth_deg, r.steps[i].azimuth_deg) << i;
      EXPECT_EQ(walk.placement.steps[i].x, placement.steps[i].x) << i;
      EXPECT_EQ(walk.placement.steps[i].y, placement.steps[i].y) << i;
    }
  }
}

TEST(ReconstructWalk, TheOverridesReachTheEngineThroughTheSession) {
  Session s = loop(1);
  WalkOptions o;
  o.height_m = 1.62;
  o.declination_deg = 3.5;
  o.step_model = traverse::geo::walker_step_model(0.3, 0.25);
  const auto walk = reconstruct_walk(s, o);
  EXPECT_EQ(s.subject.height_m, 1.62);
  EXPECT_EQ(s.calibration.declination_deg, 3.5);
  EXPECT_EQ(walk.reconstruction.summary.declination_deg, 3.5);
  // The walker's own model keeps the seeded scatter.
  const auto seeded =
      traverse::engine::seed_step_model(traverse::engine::kNaN, traverse::engine::kNaN);
  EXPECT_EQ(o.step_model->sigma_k, seeded.sigma_k);
  EXPECT_EQ(o.step_model->a_m, 0.3);
}

TEST(ReconstructWalk, TheGridIsGivenOrLearntFromEarlierWalks) {
  traverse::engine::WallEvidence pooled;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    Session s = loop(seed);
    const auto walk = reconstruct_walk(s, {});
    ASSERT_TRUE(walk.reconstruction.summary.walls) << seed;
    pooled.merge(*walk.reconstruction.summary.walls);
  }
  ASSERT_EQ(pooled.sessions, 3);
  ASSERT_TRUE(traverse::engine::learnt_grid_azimuth_deg(pooled));

  Session s = loop(4);
  WalkOptions learnt;
  learnt.walls = &pooled;
  EXPECT_EQ(reconstruct_walk(s, learnt).reconstruction.summary.grid_learnt_sessions, 3);

  WalkOptions given = learnt;  // a grid read off a floor plan wins over the walls
  given.grid_azimuth_deg = 12;
  const auto walk = reconstruct_walk(s, given);
  EXPECT_EQ(walk.reconstruction.summary.grid_learnt_sessions, 0);
  EXPECT_NEAR(walk.reconstruction.summary.grid_azimuth_deg, 12, 1e-9);
}

TEST(ReconstructWalk, AnUnknownCrsIsTheCallersMistake) {
  Session s = loop(1);
  WalkOptions o;
  o.crs = "EPSG:99999";
  EXPECT_THROW(reconstruct_walk(s, o), traverse::geo::UnknownCrs);
  EXPECT_THROW(reconstruct_walk(s, o), std::invalid_argument);  // what callers caught before
}

}  // namespace
