// The building's grid holding the heading where neither compass nor gyroscope can: a city walk
// on a north–south / east–west street grid with no magnetometer after the start and a gyroscope
// bias the still period did not see.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "sim/simulator.hpp"
#include "tests/sim_truth.hpp"

namespace {

using traverse::testing::mean_azimuth_error;

// No compass after t = 60 s, and a bias of 0.1°/s about every axis appearing after the still
// period: the gyroscope alone drifts by tens of degrees over the walk.
traverse::engine::Session drifting(const traverse::engine::Session& original) {
  traverse::engine::Session s = original;
  auto& m = s.magnetometer;
  traverse::engine::Vec3Series kept;
  for (std::size_t i = 0; i < m.size() && m.t[i] < 60; ++i) {
    kept.t.push_back(m.t[i]);
    kept.x.push_back(m.x[i]);
    kept.y.push_back(m.y[i]);
    kept.z.push_back(m.z[i]);
  }
  m = std::move(kept);
  constexpr double kBias = 0.1 * 3.14159265358979 / 180;
  auto& g = s.gyroscope;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.t[i] > 40) {
      g.x[i] += kBias;
      g.y[i] += kBias;
      g.z[i] += kBias;
    }
  return s;
}

}  // namespace

TEST(BuildingGrid, HoldsTheHeadingOfAWalkAlongItsStreets) {
  const auto sim = traverse::sim::simulate("intermittent-gnss");
  traverse::engine::Session s = drifting(sim.session);
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  for (const auto mode : {traverse::engine::Mode::realtime, traverse::engine::Mode::post}) {
    const auto free = traverse::engine::reconstruct(s, config, mode);
    auto with_grid = config;
    with_grid.grid_azimuth_deg = 270;  // any of the four directions names the grid
    const auto held = traverse::engine::reconstruct(s, with_grid, mode);
    const double e_free = mean_azimuth_error(free, sim.truth, 60);
    const double e_grid = mean_azimuth_error(held, sim.truth, 60);
    std::printf("%s: mean |azimuth error| after 60 s %.1f deg free, %.1f deg with the grid\n",
                mode == traverse::engine::Mode::post ? "post" : "realtime", e_free, e_grid);
    EXPECT_GT(e_free, 10.0);  // the drift is real
    EXPECT_LT(e_grid, 4.0);   // the device swings ±2.5° about the walk at alternate steps
    EXPECT_EQ(free.summary.grid_aligned_steps, 0);
    EXPECT_GT(held.summary.grid_aligned_steps, held.summary.steps / 2);
    EXPECT_NEAR(held.summary.grid_azimuth_deg, 0.0, 1e-9);
  }
}

TEST(BuildingGrid, AGridFarFromTheWalkChangesNothing) {
  // The block's sides run at 20° and 110°; walls at 65° are never within the capture angle.
  const auto sim = traverse::sim::simulate("loop");
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto plain = traverse::engine::reconstruct(s, config);
  config.grid_azimuth_deg = 65;
  const auto r = traverse::engine::reconstruct(s, config);
  EXPECT_EQ(r.summary.grid_aligned_steps, 0);
  ASSERT_EQ(r.steps.size(), plain.steps.size());
  int differ = 0;
  for (std::size_t i = 0; i < r.steps.size(); ++i)
    differ += r.steps[i].azimuth_deg != plain.steps[i].azimuth_deg;
  EXPECT_EQ(differ, 0);
}
