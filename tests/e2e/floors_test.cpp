// Altitude and floors through the whole engine (seed §6, Figure 6): two floors up the stairs
// and two floors down in an elevator, from a surveyed mark on floor 0.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "sim/simulator.hpp"
#include "tests/sim_truth.hpp"

namespace {

using traverse::testing::true_height;

}  // namespace

TEST(Floors, StairsAndAnElevatorEndOnTheRightFloorAndHeight) {
  traverse::sim::ScenarioOptions o;
  const auto sim = traverse::sim::simulate("floors", o);
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  config.storey_height_m = 3.06;
  for (const auto mode : {traverse::engine::Mode::realtime, traverse::engine::Mode::post}) {
    const auto r = traverse::engine::reconstruct(s, config, mode);
    ASSERT_GT(r.steps.size(), 100u);
    const double h0 = r.steps.front().altitude_m - true_height(sim.truth, r.steps.front().t);
    // The top of the stairs: the highest true point before the ride.
    const traverse::engine::Step* top = nullptr;
    int stairs = 0, stairs_up = 0;
    for (const auto& st : r.steps) {
      if (!top || true_height(sim.truth, st.t) > true_height(sim.truth, top->t) + 1e-9) top = &st;
      stairs += st.vertical_mode == traverse::engine::VerticalMode::stairs;
      stairs_up += st.motion == traverse::engine::MotionType::stairs_up;
    }
    const double top_error = top->altitude_m - h0 - true_height(sim.truth, top->t);
    const auto& last = r.steps.back();
    const double end_error = last.altitude_m - h0 - true_height(sim.truth, last.t);
    std::printf(
        "%s: top of the stairs %.2f m (error %+.2f), floor %d; end %.2f m (error %+.2f), "
        "floor %d; %zu ride(s)%s; %d steps on stairs\n",
        mode == traverse::engine::Mode::post ? "post" : "realtime", top->altitude_m, top_error,
        top->floor.value_or(-99), last.altitude_m, end_error, last.floor.value_or(-99),
        r.summary.elevator_rides.size(),
        r.summary.elevator_rides.empty()
            ? ""
            : (" of " + std::to_string(r.summary.elevator_rides.front().height_m) + " m").c_str(),
        stairs);
    EXPECT_LE(std::abs(top_error), 0.3);  // the target
    EXPECT_LE(std::abs(end_error), 0.3);
    EXPECT_EQ(top->floor, 2);
    EXPECT_EQ(last.floor, 0);
    EXPECT_GE(stairs, 30);
    EXPECT_GE(stairs_up, 30);
    ASSERT_EQ(r.summary.elevator_rides.size(), 1u);
    const auto& ride = r.summary.elevator_rides.front();
    EXPECT_NEAR(ride.height_m, -6.12, 0.3);
    for (const auto& st : r.steps) EXPECT_FALSE(st.t > ride.t_start && st.t < ride.t_end) << st.t;
  }
}

TEST(Floors, TwoFloorsDownTheStairsAsInTheSeedsFigure6) {
  const auto sim = traverse::sim::simulate("stairs-down");
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  config.storey_height_m = 3.91;
  const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  ASSERT_FALSE(r.steps.empty());
  const double h0 = r.steps.front().altitude_m - true_height(sim.truth, r.steps.front().t);
  const auto& last = r.steps.back();
  const double error = last.altitude_m - h0 - true_height(sim.truth, last.t);
  int stairs = 0;
  for (const auto& st : r.steps) stairs += st.motion == traverse::engine::MotionType::stairs_down;
  std::printf("7.82 m down: end error %+.2f m, floor %d, %d steps stairs_down\n", error,
              last.floor.value_or(-99), stairs);
  EXPECT_LE(std::abs(error), 0.3);
  EXPECT_EQ(last.floor, -2);
  EXPECT_GE(stairs, 40);
}

TEST(Floors, ASlopeIsFollowedAsASlopeNotAsStairs) {
  const auto sim = traverse::sim::simulate("slope");
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  ASSERT_FALSE(r.steps.empty());
  const double h0 = r.steps.front().altitude_m - true_height(sim.truth, r.steps.front().t);
  double worst = 0, top = -1e9;
  int slope = 0, stairs = 0;
  for (const auto& st : r.steps) {
    stairs += st.vertical_mode == traverse::engine::VerticalMode::stairs;
    worst = std::max(worst, std::abs(st.altitude_m - h0 - true_height(sim.truth, st.t)));
    top = std::max(top, st.altitude_m - h0);
    slope += st.vertical_mode == traverse::engine::VerticalMode::slope;
  }
  std::printf(
      "slope: top %.2f m (5 m true), worst altitude error %.2f m, %d of %zu steps slope, "
      "%d stairs\n",
      top, worst, slope, r.steps.size(), stairs);
  EXPECT_NEAR(top, 5.0, 0.5);
  EXPECT_LT(worst, 1.0);
  EXPECT_GT(slope, static_cast<int>(r.steps.size()) / 3);
  EXPECT_EQ(stairs, 0);  // a ramp is not stairs
}
