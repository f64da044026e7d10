// Motion patterns through the whole engine (seed §2, Figure 2): on the simulator's walk of all
// eight motions, every step carries its motion; backward and side-steps move the walker the way
// they went, and turning on the spot moves nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "sim/simulator.hpp"
#include "tests/sim_truth.hpp"

namespace {

using traverse::testing::nearest_truth_step;

struct Scored {
  int steps = 0, right = 0;
  double azimuth_error_sum = 0;
  int displaced = 0;
  double turning_length_m = 0;
};

Scored score(const std::string& placement, std::uint64_t seed) {
  traverse::sim::ScenarioOptions o;
  o.seed = seed;
  o.placement = placement;
  o.store_calibration = true;  // the walk has no calibration turn: the heading is the compass's
  const auto sim = traverse::sim::simulate("motion-patterns", o);
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  // Every gait of the walk, turns on the spot included, is walking: none is taken for the
  // device being handled.
  EXPECT_EQ(r.summary.steps_while_handled, 0) << placement << " seed " << seed;
  Scored out;
  std::map<std::string, std::pair<int, int>> by_truth;
  std::map<std::string, std::pair<double, int>> azimuth_by_truth;
  for (const auto& st : r.steps) {
    const traverse::sim::TruthStep* best = nearest_truth_step(sim.truth, st.t);
    if (!best || std::abs(best->t - st.t) > 0.3) continue;  // not a true step
    ++out.steps;
    const bool right = st.motion == best->motion;
    out.right += right;
    auto& b = by_truth[std::string(traverse::engine::to_string(best->motion))];
    ++b.second;
    b.first += right;
    if (traverse::engine::displaces(best->motion) && right) {
      ++out.displaced;
      const double e = std::abs(std::remainder(st.azimuth_deg - best->azimuth_deg, 360.0));
      out.azimuth_error_sum += e;
      auto& a = azimuth_by_truth[std::string(traverse::engine::to_string(best->motion))];
      a.first += e;
      ++a.second;
    }
    if (st.motion == traverse::engine::MotionType::turning) out.turning_length_m += st.length_m;
  }
  std::printf("%s seed %llu: %d of %d steps right;", placement.c_str(),
              static_cast<unsigned long long>(seed), out.right, out.steps);
  for (const auto& [k, v] : by_truth) std::printf(" %s %d/%d", k.c_str(), v.first, v.second);
  std::printf("\n  mean |azimuth error|:");
  for (const auto& [k, v] : azimuth_by_truth)
    std::printf(" %s %.1f", k.c_str(), v.first / v.second);
  std::printf("\n");
  return out;
}

}  // namespace

TEST(Motion, EveryStepCarriesItsMotionAndMovesThatWay) {
  for (const char* placement : {"belt", "hand"}) {
    for (std::uint64_t seed : {21u, 22u}) {
      const Scored s = score(placement, seed);
      ASSERT_GT(s.steps, 100);
      EXPECT_GE(s.right, 0.95 * s.steps) << placement << " seed " << seed;  // the target
      // Backward +180°, side-steps ±90°: the walking azimuth is the true direction of motion.
      EXPECT_LT(s.azimuth_error_sum / s.displaced, 8.0) << placement;
      EXPECT_EQ(s.turning_length_m, 0.0);  // turning on the spot does not move the walker
    }
  }
}
