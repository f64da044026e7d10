#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "sim/rotation.hpp"
#include "sim/walk_plan.hpp"

namespace traverse::sim {
namespace {

Script l_shaped() {  // 150 m north, a right-angle corner, 100 m east
  Script s;
  s.name = "l-shaped";
  s.still_s = 10;
  s.route = {{0, 0, "A"}, {0, 150, "B"}, {100, 150, "C"}};
  return s;
}

TEST(SimWalkPlan, LegsEndOnTheirWaypoints) {
  Random r(3, 1);
  const WalkPlan plan = plan_walk(l_shaped(), StepModel{}, r);
  ASSERT_GT(plan.steps.size(), 300u);
  EXPECT_NEAR(plan.steps.back().e1_m, 100, 1e-9);
  EXPECT_NEAR(plan.steps.back().n1_m, 150, 1e-9);
  ASSERT_EQ(plan.arrivals.size(), 3u);
  EXPECT_NEAR(plan.arrivals[1].e_m, 0, 1e-9);
  EXPECT_NEAR(plan.arrivals[1].n_m, 150, 1e-9);
  EXPECT_DOUBLE_EQ(plan.arrivals[0].t, 10);  // walking starts when the still period ends
  // The steps chain: each begins where and when the previous ended.
  for (std::size_t i = 1; i < plan.steps.size(); ++i) {
    ASSERT_DOUBLE_EQ(plan.steps[i].t_begin, plan.steps[i - 1].t_end);
    ASSERT_NEAR(plan.steps[i].e0_m, plan.steps[i - 1].e1_m, 1e-9);
    ASSERT_NEAR(plan.steps[i].n0_m, plan.steps[i - 1].n1_m, 1e-9);
  }
  EXPECT_TRUE(plan.steps.front().bout_first);
  EXPECT_TRUE(plan.steps.back().bout_last);
  EXPECT_EQ(plan.bouts.size(), 1u);
  EXPECT_NEAR(plan.duration_s, plan.steps.back().t_end + 5, 1e-9);
  const double walked =
      std::accumulate(plan.steps.begin(), plan.steps.end(), 0.0,
                      [](double a, const PlannedStep& s) { return a + s.length_m; });
  EXPECT_NEAR(walked, plan.distance_m, 1e-9);
  EXPECT_GT(plan.distance_m, 250);  // the corner bulges a little beyond 250 m
  EXPECT_LT(plan.distance_m, 252);
}

TEST(SimWalkPlan, CornerIsSpreadOverThreeSteps) {
  Random r(3, 1);
  const WalkPlan plan = plan_walk(l_shaped(), StepModel{}, r);
  std::size_t first_turned = 0;
  while (plan.steps[first_turned].azimuth_rad < 1e-6) ++first_turned;
  // 90° → round(90/30) = 3 corner steps at 15°, 45°, 75°, then east.
  EXPECT_NEAR(plan.steps[first_turned].azimuth_rad / kDegree, 15, 1e-9);
  EXPECT_NEAR(plan.steps[first_turned + 1].azimuth_rad / kDegree, 45, 1e-9);
  EXPECT_NEAR(plan.steps[first_turned + 2].azimuth_rad / kDegree, 75, 1e-9);
  EXPECT_NEAR(plan.steps[first_turned + 3].azimuth_rad / kDegree, 90, 3);  // re-aimed at C
  EXPECT_NEAR(plan.steps[first_turned - 1].n1_m, 150, 1e-9);
}

TEST(SimWalkPlan, StepsFollowTheModelWithTableOneVariation) {
  Script s = l_shaped();
  s.route = {{0, 0, "A"}, {0, 3000, "B"}};  // ~4000 steps for the statistics
  Random r(11, 1);
  const StepModel model;
  const WalkPlan plan = plan_walk(s, model, r);
  double sum = 0, sum2 = 0;
  for (const PlannedStep& p : plan.steps) {
    ASSERT_GE(p.frequency_hz, 1.6);
    ASSERT_LE(p.frequency_hz, 2.1);
    ASSERT_NEAR(p.t_end - p.t_begin, 1 / p.frequency_hz, 1e-12);
    const double residual = p.length_m - model.length(p.frequency_hz);
    sum += residual;
    sum2 += residual * residual;
  }
  const double n = static_cast<double>(plan.steps.size());
  const double sigma = std::sqrt(sum2 / n - std::pow(sum / n, 2));
  EXPECT_NEAR(sum / n, 0, 0.004);   // the leg scaling changes lengths by well under 1 %
  EXPECT_NEAR(sigma, 0.05, 0.004);  // σ ≈ 5 cm at 1.8 Hz (seed Table 1, normal walk)
  EXPECT_NEAR(model.sigma(1.8), 0.05, 1e-12);
  EXPECT_NEAR(model.sigma(1.6), 0.05 * std::sqrt(1.8 / 1.6), 1e-12);  // σ² ∝ 1/f
}

TEST(SimWalkPlan, StopsSplitBoutsAndHandlingCutsStillPeriods) {
  Script s = l_shaped();
  s.route[1].stop_s = 20;
  s.handling = {{3, 1, 2, 10, 0, 0, 0}};  // 3 s .. 7 s
  Random r(5, 1);
  const WalkPlan plan = plan_walk(s, StepModel{}, r);
  ASSERT_EQ(plan.bouts.size(), 2u);
  EXPECT_NEAR(plan.bouts[1].first - plan.bouts[0].second, 20, 1e-9);
  ASSERT_EQ(plan.still.size(), 4u);  // [0, 2.8], [7.5, 10], the stop, the end
  EXPECT_DOUBLE_EQ(plan.still[0].first, 0);
  EXPECT_DOUBLE_EQ(plan.still[0].second, 2.8);
  EXPECT_DOUBLE_EQ(plan.still[1].first, 7.5);
  EXPECT_DOUBLE_EQ(plan.still[1].second, 10);
  EXPECT_NEAR(plan.still[2].first, plan.bouts[0].second + kSettleS, 1e-9);
  EXPECT_NEAR(plan.still[2].second, plan.bouts[1].first, 1e-9);
}

TEST(SimWalkPlan, RejectsWaypointsTooCloseForACorner) {
  Script s = l_shaped();
  s.route = {{0, 0, "A"}, {0, 50, "B"}, {1, 50.5, "C"}};
  Random r(5, 1);
  EXPECT_THROW(plan_walk(s, StepModel{}, r), std::logic_error);
}

}  // namespace
}  // namespace traverse::sim
