// One altitude datum per walk (issue 27): a walk whose only known height is a control point
// reached 100 s after the first step. Post-processing gives the whole walk that height's datum;
// real time says which datum each step is in, and never climbs within one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "sim/simulator.hpp"
#include "tests/sim_altitude.hpp"

namespace {

using traverse::engine::AltitudeDatum;
using traverse::testing::max_false_altitude_step;
using traverse::testing::true_ellipsoidal_height;

struct LateWalk {
  traverse::sim::Simulation sim;
  traverse::engine::EngineConfig config;
  double t_mark = 0;  // when the walker is at the survey mark

  traverse::engine::Reconstruction reconstructed(traverse::engine::Mode mode) const {
    auto r = traverse::engine::reconstruct(sim.session, config, mode);
    EXPECT_GT(r.steps.size(), 200u);
    return r;
  }
  // |error| of a step's altitude against the true height above the ellipsoid.
  double error(const traverse::engine::Step& s) const {
    return std::abs(s.altitude_m - true_ellipsoidal_height(sim.truth, s.t));
  }
};

LateWalk late_walk() {
  LateWalk w{traverse::sim::simulate("late-control-point"), {}};
  w.config = traverse::engine::config_for(w.sim.session);
  traverse::geo::resolve_earth_field(w.sim.session, w.config);
  w.t_mark = w.sim.session.control_points.at(0).t;
  return w;
}

// The barometer's error over the ±10 s around the mark: its resolution and the filter's lag on
// a 5 % street, a few decimetres (engine_altitude_test); the mark itself is known to 0.2 m.
constexpr double kNearMarkM = 0.5;
constexpr double kNearMarkS = 10;
// Seed §6 keeps the barometric altitude to about a metre over a walk of minutes: the weather's
// 1 hPa/h and the level filter's hold, so the start is absolute to that.
constexpr double kWalkM = 1.0;

}  // namespace

TEST(AltitudeDatum, TheControlPointIsReachedAboutHundredSecondsAfterTheFirstStep) {
  const LateWalk w = late_walk();
  const auto& cps = w.sim.session.control_points;
  ASSERT_EQ(cps.size(), 1u);
  EXPECT_TRUE(std::isfinite(cps.front().alt));
  EXPECT_NEAR(w.t_mark - w.sim.truth.steps.front().t, 100, 15);
}

TEST(AltitudeDatum, PostProcessingPutsTheWholeWalkAboveTheEllipsoid) {
  const LateWalk w = late_walk();
  const auto r = w.reconstructed(traverse::engine::Mode::post);
  double worst_near = 0, worst = 0;
  for (const auto& s : r.steps) {
    EXPECT_EQ(s.altitude_datum, AltitudeDatum::ellipsoid) << "step " << s.index;
    worst = std::max(worst, w.error(s));
    if (std::abs(s.t - w.t_mark) <= kNearMarkS) worst_near = std::max(worst_near, w.error(s));
  }
  const double false_step = max_false_altitude_step(r.steps, w.sim.truth);
  std::printf(
      "post: largest false step %.3f m; |error| %.2f m within %.0f s of the mark, %.2f m "
      "over the walk; start height %.2f m\n",
      false_step, worst_near, kNearMarkS, worst, r.summary.start_height_m);
  EXPECT_LE(false_step, 1.0);  // the target
  EXPECT_LE(worst_near, kNearMarkM);
  EXPECT_LE(worst, kWalkM);
}

TEST(AltitudeDatum, RealTimeSaysWhichDatumEachStepIsIn) {
  const LateWalk w = late_walk();
  const auto r = w.reconstructed(traverse::engine::Mode::realtime);
  int before = 0, after = 0;
  double worst_near = 0;
  for (const auto& s : r.steps) {
    const bool passed = s.t > w.t_mark;
    EXPECT_EQ(s.altitude_datum, passed ? AltitudeDatum::ellipsoid : AltitudeDatum::start)
        << "step " << s.index << " at " << s.t;
    (passed ? after : before)++;
    if (passed && s.t - w.t_mark <= kNearMarkS) worst_near = std::max(worst_near, w.error(s));
  }
  const double false_step = max_false_altitude_step(r.steps, w.sim.truth, true);
  std::printf(
      "realtime: %d steps relative to the start, %d above the ellipsoid; largest false "
      "step within a datum %.3f m (%.1f m across the change); |error| %.2f m within %.0f s "
      "after the mark\n",
      before, after, false_step, max_false_altitude_step(r.steps, w.sim.truth), worst_near,
      kNearMarkS);
  EXPECT_GT(before, 100);
  EXPECT_GT(after, 50);
  EXPECT_LE(false_step, 1.0);
  EXPECT_LE(worst_near, kNearMarkM);
}

// A start surveyed without a height (a landmark on a plan) places the walk from the first step;
// the mark's height, reached later, is still the walk's first known height.
TEST(AltitudeDatum, AStartWithoutAHeightLeavesItToTheLaterMark) {
  LateWalk w = late_walk();
  traverse::engine::ControlPoint start;
  start.t = w.sim.truth.steps.front().t - 1;
  start.lat = w.sim.truth.lat0;
  start.lon = w.sim.truth.lon0;
  start.name = "start, no height";
  auto& cps = w.sim.session.control_points;
  cps.insert(cps.begin(), start);
  w.config = traverse::engine::config_for(w.sim.session);
  traverse::geo::resolve_earth_field(w.sim.session, w.config);
  const auto live = w.reconstructed(traverse::engine::Mode::realtime);
  EXPECT_EQ(live.summary.control_points_used, 1);
  for (const auto& s : live.steps)
    EXPECT_EQ(s.altitude_datum, s.t > w.t_mark ? AltitudeDatum::ellipsoid : AltitudeDatum::start)
        << "step " << s.index << " at " << s.t;
  const auto post = w.reconstructed(traverse::engine::Mode::post);
  EXPECT_LE(max_false_altitude_step(post.steps, w.sim.truth), 1.0);
  for (const auto& s : post.steps) {
    EXPECT_EQ(s.altitude_datum, AltitudeDatum::ellipsoid) << "step " << s.index;
    EXPECT_LE(w.error(s), kWalkM) << "step " << s.index;
  }
}
