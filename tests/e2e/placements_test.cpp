// Step counting for every placement through the whole engine: the simulator's carried gaits
// (a thigh swinging a pocket, an arm swinging a hand, a bag on its strap) are walking, counted
// within two steps of the truth and never taken for the device being handled; standing while
// the device is handled still walks nowhere, wherever it was carried.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "sim/motion.hpp"
#include "sim/simulator.hpp"

namespace {

traverse::engine::Reconstruction run(const std::string& scenario, const std::string& placement,
                                     std::uint64_t seed, traverse::engine::Mode mode) {
  traverse::sim::ScenarioOptions o;
  o.seed = seed;
  o.placement = placement;
  const auto sim = traverse::sim::simulate(scenario, o);
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  return traverse::engine::reconstruct(s, config, mode);
}

TEST(Placements, EveryGaitsStepsAreCounted) {
  for (const std::string& placement : traverse::sim::placement_names())
    for (std::uint64_t seed : {1u, 2u}) {
      traverse::sim::ScenarioOptions o;
      o.seed = seed;
      o.placement = placement;
      const auto truth =
          static_cast<int>(traverse::sim::simulate("straight", o).truth.steps.size());
      const auto r = run("straight", placement, seed, traverse::engine::Mode::realtime);
      std::printf("[ steps    ] %-14s seed %llu: %d of %d, %d while handled\n", placement.c_str(),
                  static_cast<unsigned long long>(seed), r.summary.steps, truth,
                  r.summary.steps_while_handled);
      EXPECT_NEAR(r.summary.steps, truth, 2) << placement << " seed " << seed;
      EXPECT_EQ(r.summary.steps_while_handled, 0) << placement << " seed " << seed;
    }
}

TEST(Placements, AWalkStartedWhileHandledIsCounted) {
  // The device is put back as the walk starts: the handling's turn over is in the first steps,
  // the carrier's swing in all the others (the Sensor Logger pocket walk: 0 of 28 steps when
  // every swing after such a start was taken for more handling).
  for (const std::string& placement : traverse::sim::placement_names()) {
    traverse::sim::ScenarioOptions o;
    o.placement = placement;
    const auto truth =
        static_cast<int>(traverse::sim::simulate("glance-and-walk", o).truth.steps.size());
    const auto r = run("glance-and-walk", placement, 1, traverse::engine::Mode::realtime);
    std::printf("[ steps    ] %-14s glance and walk: %d of %d, %d while handled\n",
                placement.c_str(), r.summary.steps, truth, r.summary.steps_while_handled);
    EXPECT_NEAR(r.summary.steps, truth, 2) << placement;
  }
}

TEST(Placements, StandingHandledWalksNowhere) {
  for (const std::string& placement : traverse::sim::placement_names()) {
    const auto r = run("standing", placement, 1, traverse::engine::Mode::post);
    EXPECT_EQ(r.summary.steps, 0) << placement;
    EXPECT_EQ(r.summary.distance_m, 0.0) << placement;
  }
}

}  // namespace
