// The misalignment between the declared forward axis and the walking direction, estimated from
// the acceleration pattern of a simulated walk whose device is turned on purpose.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/engine.hpp"
#include "engine/misalignment.hpp"
#include "sim/simulator.hpp"

namespace {

double wrap180(double a) {
  return std::remainder(a, 360.0);
}

}  // namespace

TEST(Misalignment, PrincipalAxisOfASyntheticSurge) {
  // Surges along an axis 30° clockwise of forward, a weaker sway across it.
  traverse::engine::MisalignmentEstimator m;
  const double a = 30 * M_PI / 180;
  for (int i = 0; i < 3000; ++i) {
    const double t = i * 0.01;
    const double surge = 2.0 * std::sin(2 * M_PI * 1.8 * t);
    const double sway = 0.5 * std::sin(2 * M_PI * 0.9 * t);
    // forward/right components of surge·(cos a, sin a) + sway·(−sin a, cos a)
    m.add(surge * std::cos(a) - sway * std::sin(a), surge * std::sin(a) + sway * std::cos(a), 0.01);
  }
  ASSERT_TRUE(m.estimate_rad().has_value());
  EXPECT_NEAR(*m.estimate_rad() * 180 / M_PI, 30.0, 0.5);
  EXPECT_GT(m.axis_ratio(), 10.0);
  EXPECT_TRUE(m.confident());
  traverse::engine::MisalignmentEstimator round;  // no preferred axis: not confident
  for (int i = 0; i < 3000; ++i) {
    const double t = i * 0.01;
    round.add(std::cos(2 * M_PI * 1.8 * t), std::sin(2 * M_PI * 1.8 * t), 0.01);
  }
  EXPECT_FALSE(round.confident());
}

TEST(Misalignment, ATurnedPhoneInAPocketIsFollowed) {
  traverse::sim::ScenarioOptions o;
  o.placement = "hand";
  o.misalignment_deg = 25;  // the device points 25° clockwise of the walk
  const auto sim = traverse::sim::simulate("loop", o);
  traverse::engine::Session s = sim.session;
  s.device.placement = traverse::engine::DevicePlacement::pocket;  // the declared axis is only a
                                                                   // rough guess: estimate freely
  const auto r = traverse::engine::reconstruct(s, traverse::engine::config_for(s));
  EXPECT_EQ(r.summary.misalignment_source, "estimated");
  EXPECT_NEAR(r.summary.misalignment_deg, -25.0, 6.0);
  // The walking azimuths then follow the truth (steps matched by time).
  const auto& truth = sim.truth.steps;
  double sum = 0;
  int n = 0;
  std::size_t j = 0;
  for (const auto& st : r.steps) {
    if (st.t < 60) continue;  // the estimate needs some walking first
    while (j + 1 < truth.size() && std::abs(truth[j + 1].t - st.t) < std::abs(truth[j].t - st.t))
      ++j;
    sum += std::abs(wrap180(st.azimuth_deg - truth[j].azimuth_deg));
    ++n;
  }
  ASSERT_GT(n, 100);
  EXPECT_LT(sum / n, 8.0) << "misalignment " << r.summary.misalignment_deg;
  std::printf("misalignment %.1f deg, mean |azimuth error| %.1f deg\n", r.summary.misalignment_deg,
              sum / n);
}
