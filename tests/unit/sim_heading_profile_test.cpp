#include <gtest/gtest.h>

#include <stdexcept>

#include "sim/heading_profile.hpp"
#include "sim/rotation.hpp"

namespace traverse::sim {
namespace {

TEST(SimHeadingProfile, TurnBetweenRestingKnotsIsSmoothstep) {
  const HeadingProfile p({{10, 0, 0}, {18, 2 * kPi, 0}});  // a full turn in 8 s
  EXPECT_DOUBLE_EQ(p.azimuth(5), 0);
  EXPECT_DOUBLE_EQ(p.azimuth(20), 2 * kPi);
  EXPECT_NEAR(p.azimuth(14), kPi, 1e-12);
  // 3s² − 2s³ at s = 1/4: 5/32 of the turn; rate peaks at 1.5 × the mean rate.
  EXPECT_NEAR(p.azimuth(12), 2 * kPi * 5.0 / 32, 1e-12);
  EXPECT_NEAR(p.rate(14), 1.5 * 2 * kPi / 8, 1e-12);
  EXPECT_DOUBLE_EQ(p.rate(10), 0);
  EXPECT_DOUBLE_EQ(p.rate(25), 0);
}

TEST(SimHeadingProfile, RateIntegratesToTheHeadingChange) {
  const HeadingProfile p({{0, 1, 0}, {1, 1.2}, {2.5, 1.9}, {3, 2.0}, {4, 2.0, 0}});
  double integral = 0;
  const int n = 4000;  // Simpson over [0, 4]: each cubic piece is integrated exactly
  for (int i = 0; i <= n; ++i) {
    const double t = 4.0 * i / n, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    integral += w * p.rate(t);
  }
  integral *= 4.0 / n / 3;
  EXPECT_NEAR(integral, p.azimuth(4) - p.azimuth(0), 1e-9);
  EXPECT_NEAR(p.azimuth(2.5), 1.9, 1e-12);  // passes through its knots
}

TEST(SimHeadingProfile, CatmullRomKeepsAConstantRateConstant) {
  const HeadingProfile p({{0, 0, 0.5}, {1, 0.5}, {2, 1.0}, {3, 1.5, 0.5}});
  for (double t = 0.1; t < 3; t += 0.37) {
    EXPECT_NEAR(p.azimuth(t), 0.5 * t, 1e-12);
    EXPECT_NEAR(p.rate(t), 0.5, 1e-12);
  }
}

TEST(SimHeadingProfile, RejectsKnotsOutOfOrder) {
  EXPECT_THROW(HeadingProfile({{0, 0}, {2, 1}, {2, 1}}), std::logic_error);
}

}  // namespace
}  // namespace traverse::sim
