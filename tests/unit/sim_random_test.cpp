#include <gtest/gtest.h>

#include <cmath>

#include "sim/random.hpp"

namespace traverse::sim {
namespace {

TEST(SimRandom, SameSeedAndStreamRepeat) {
  Random a(7, 3), b(7, 3);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.uniform(), b.uniform());
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.normal(), b.normal());
}

TEST(SimRandom, StreamsAndSeedsDiffer) {
  Random a(7, 3), b(7, 4), c(8, 3);
  int same_stream = 0, same_seed = 0;
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    same_stream += x == b.uniform();
    same_seed += x == c.uniform();
  }
  EXPECT_EQ(same_stream, 0);
  EXPECT_EQ(same_seed, 0);
}

TEST(SimRandom, UniformMomentsAndRange) {
  Random r(1, 1);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.003);  // σ of the mean: 0.00065
  EXPECT_NEAR(sum2 / n - std::pow(sum / n, 2), 1.0 / 12, 0.002);
  const double x = r.uniform(-3, 5);
  EXPECT_GE(x, -3);
  EXPECT_LT(x, 5);
}

TEST(SimRandom, NormalMoments) {
  Random r(2, 1);
  const int n = 200000;
  double sum = 0, sum2 = 0, beyond_2sigma = 0;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    sum += z;
    sum2 += z * z;
    beyond_2sigma += std::abs(z) > 2;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.012);   // σ of the mean: 0.0022
  EXPECT_NEAR(sum2 / n, 1.0, 0.015);  // σ of the variance: 0.0032
  EXPECT_NEAR(beyond_2sigma / n, 0.0455, 0.003);
  Random s(2, 1);
  EXPECT_DOUBLE_EQ(s.normal(10, 3), 10 + 3 * Random(2, 1).normal());
}

}  // namespace
}  // namespace traverse::sim
