#include <gtest/gtest.h>

#include "tests/unit/test_normal.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "engine/adjustment.hpp"
#include "engine/traverse.hpp"

namespace traverse::engine {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

Step make_step(double d, double sigma_d, double az_deg, double sigma_az_deg) {
  Step s;
  s.length_m = d;
  s.sigma_length_m = sigma_d;
  s.azimuth_deg = az_deg;
  s.sigma_azimuth_deg = sigma_az_deg;
  return s;
}

std::vector<Step> straight(int n, double d, double sigma_d, double az_deg, double sigma_az_deg) {
  return std::vector<Step>(static_cast<std::size_t>(n),
                           make_step(d, sigma_d, az_deg, sigma_az_deg));
}

// The displacement covariance of one step, J diag(σd², σα²) Jᵀ plus the default floor (0.1 mm)².
struct StepCovariance {
  double ee, nn, en;
};
StepCovariance step_covariance(double d, double sigma_d, double az_rad, double sigma_az_rad) {
  const double s = std::sin(az_rad), c = std::cos(az_rad);
  const double vd = sigma_d * sigma_d, va = sigma_az_rad * sigma_az_rad, fl = 1e-8;
  return {s * s * vd + d * d * c * c * va + fl, c * c * vd + d * d * s * s * va + fl,
          s * c * vd - d * d * s * c * va};
}

TEST(AdjustmentStraight, TransverseMisclosureIsDistributedLinearly) {
  // 100 steps of 0.75 m due north end at (0, 75); the known end is at (2, 75), both ends hard.
  // Identical steps share the correction equally, so summit k moves 2·k/100 m east.
  const auto steps = straight(100, 0.75, 0.05, 0.0, 2.0);
  const auto r = adjust_traverse(steps, 0, 0, {{-1, 0, 0, 0}, {99, 2.0, 75.0, 0}});
  ASSERT_EQ(r.e.size(), 101u);
  ASSERT_EQ(r.length_m.size(), 100u);
  EXPECT_NEAR(r.e[0], 0.0, 1e-6);
  EXPECT_NEAR(r.n[0], 0.0, 1e-6);
  EXPECT_NEAR(r.e[100], 2.0, 1e-3);
  EXPECT_NEAR(r.n[100], 75.0, 1e-3);
  for (std::size_t k = 0; k <= 100; k += 10) {
    EXPECT_NEAR(r.e[k], 0.02 * static_cast<double>(k), 1e-5) << k;
    EXPECT_NEAR(r.n[k], 0.75 * static_cast<double>(k), 1e-5) << k;
  }
  EXPECT_LT(r.residual_m[1], 1e-3);
  EXPECT_EQ(r.redundancy, 2);

  // Every adjusted step is (0.02, 0.75); a Brownian bridge between hard ends: the covariance of
  // summit k is k(n − k)/n times the step's, evaluated at the adjusted step.
  const double d = std::hypot(0.02, 0.75), az = std::atan2(0.02, 0.75);
  for (int i = 0; i < 100; i += 33) {
    EXPECT_NEAR(r.length_m[static_cast<std::size_t>(i)], d, 1e-7);
    EXPECT_NEAR(r.azimuth_rad[static_cast<std::size_t>(i)], az, 1e-7);
  }
  const auto c = step_covariance(d, 0.05, az, 2.0 * kDeg);
  EXPECT_NEAR(r.var_e[50], 25 * c.ee, 1e-3 * 25 * c.ee);
  EXPECT_NEAR(r.var_n[50], 25 * c.nn, 1e-3 * 25 * c.nn);
  EXPECT_NEAR(r.cov_en[50], 25 * c.en, 1e-3 * 25 * std::sqrt(c.ee * c.nn));
  EXPECT_NEAR(r.var_e[20], 16 * c.ee, 1e-3 * 16 * c.ee);  // 20·80/100
  EXPECT_LT(r.var_e[100], 1e-7);                          // held by the hard end
}

TEST(AdjustmentStraight, LongitudinalMisclosureIsDistributedLinearly) {
  // The same walk measured 2 m short: every step is lengthened to 0.77 m, none turns.
  const auto steps = straight(100, 0.75, 0.05, 0.0, 2.0);
  const auto r = adjust_traverse(steps, 0, 0, {{-1, 0, 0, 0}, {99, 0.0, 77.0, 0}});
  for (std::size_t k = 0; k <= 100; k += 10) {
    EXPECT_NEAR(r.e[k], 0.0, 1e-6) << k;
    EXPECT_NEAR(r.n[k], 0.77 * static_cast<double>(k), 1e-5) << k;
  }
  EXPECT_NEAR(r.length_m[37], 0.77, 1e-7);
  // χ²: each length is 2 cm off with σd = 5 cm → 100·(0.02/0.05)² = 16 (2 redundant).
  EXPECT_NEAR(r.chi_square, 16.0, 16.0 * 1e-3);
  EXPECT_NEAR(r.variance_factor, 8.0, 8.0 * 1e-3);
}

TEST(AdjustmentHeading, ThreeDegreeBiasBetweenKnownEndsIsRemoved) {
  // 100 steps of 0.7 m at a true 30°, measured at 33°; start and end known (hard). The observed
  // chord to the midpoint (35 m) is turned by 3°, so the midpoint is 2·35·sin 1.5° off before.
  constexpr int n = 100;
  const double d = 0.7, true_az = 30 * kDeg;
  const auto steps = straight(n, d, 0.05, 33.0, 2.0);
  const double end_e = n * d * std::sin(true_az), end_n = n * d * std::cos(true_az);
  const double mid_e = 50 * d * std::sin(true_az), mid_n = 50 * d * std::cos(true_az);

  Traverse before;
  for (int i = 0; i < 50; ++i) before.add({d, 0.05, 33 * kDeg, 2 * kDeg});
  const double error_before = std::hypot(before.e - mid_e, before.n - mid_n);
  EXPECT_NEAR(error_before, 2 * 35 * std::sin(1.5 * kDeg), 1e-9);  // 1.832 m

  const auto r = adjust_traverse(steps, 0, 0, {{-1, 0, 0, 0}, {n - 1, end_e, end_n, 0}});
  EXPECT_NEAR(r.e[n], end_e, 1e-3);
  EXPECT_NEAR(r.n[n], end_n, 1e-3);
  const double error_after = std::hypot(r.e[50] - mid_e, r.n[50] - mid_n);
  EXPECT_LT(error_after, 1e-3);
  EXPECT_LT(error_after, error_before / 1000);
  // By symmetry every step becomes the true one: 0.7 m at 30°.
  for (std::size_t i = 0; i < n; i += 9) {
    EXPECT_NEAR(r.length_m[i], d, 1e-7);
    EXPECT_NEAR(r.azimuth_rad[i], true_az, 1e-7);
  }
  // Gauss–Newton on (d, α): each azimuth keeps a 3° residual, no length residual, so
  // χ² = 100·(3°/2°)² = 225 over 2 redundant observations (a linearised-displacement model
  // would not give this exactly: it would shorten the steps as well as turn them).
  EXPECT_NEAR(r.chi_square, 225.0, 225.0 * 1e-3);
  EXPECT_NEAR(r.variance_factor, 112.5, 112.5 * 1e-3);
  EXPECT_GT(r.iterations, 1);
  EXPECT_LE(r.iterations, 10);
}

TEST(AdjustmentWeights, StepWithLargerAzimuthSigmaTakesTheTransverseCorrection) {
  // 100 steps north, σα = 1°, step 40 at σα = 10° (100× the transverse variance); 0.1 m east
  // misclosure. To first order the transverse corrections go as the transverse variances:
  // step 40 takes 100/199 of it, each other step 1/199.
  auto steps = straight(100, 0.75, 0.05, 0.0, 1.0);
  steps[40].sigma_azimuth_deg = 10.0;
  const auto r = adjust_traverse(steps, 0, 0, {{-1, 0, 0, 0}, {99, 0.1, 75.0, 0}});
  const double big = r.e[41] - r.e[40];
  EXPECT_NEAR(big, 0.1 * 100 / 199, 0.02 * 0.1 * 100 / 199);
  for (int i : {0, 20, 39, 41, 60, 99}) {
    const double small = r.e[static_cast<std::size_t>(i) + 1] - r.e[static_cast<std::size_t>(i)];
    EXPECT_NEAR(small, 0.1 / 199, 0.02 * 0.1 / 199) << i;
    EXPECT_GT(big, 90 * small) << i;
  }
  EXPECT_NEAR(r.e[100], 0.1, 1e-4);
}

TEST(AdjustmentWeights, StepWithLargerLengthSigmaTakesTheLongitudinalCorrection) {
  // Same idea along the path: step 10 has σd 10× the others, a 0.5 m longitudinal misclosure.
  auto steps = straight(50, 0.7, 0.02, 90.0, 1.0);
  steps[10].sigma_length_m = 0.2;
  const auto r = adjust_traverse(steps, 0, 0, {{-1, 0, 0, 0}, {49, 35.5, 0.0, 0}});
  const double big = r.length_m[10] - 0.7;
  EXPECT_NEAR(big, 0.5 * 100 / 149, 0.01 * 0.5 * 100 / 149);
  EXPECT_NEAR(r.length_m[3] - 0.7, 0.5 / 149, 0.01 * 0.5 / 149);
  EXPECT_NEAR(r.azimuth_rad[10], 90 * kDeg, 1e-6);
}

TEST(AdjustmentSeveralKnownPoints, MiddleAndEndAreBothHonoured) {
  // A curving walk with a heading bias and a scale error; known start, middle and end (hard).
  constexpr int n = 60;
  std::vector<Step> steps;
  std::vector<double> te(1, 0.0), tn(1, 0.0);
  for (int i = 0; i < n; ++i) {
    const double az = 2.0 * i, d = 0.7;
    te.push_back(te.back() + d * std::sin(az * kDeg));
    tn.push_back(tn.back() + d * std::cos(az * kDeg));
    steps.push_back(make_step(1.04 * d, 0.04, az + 2.5, 2.0));
  }
  const std::vector<KnownPoint> known = {
      {-1, 0, 0, 0}, {29, te[30], tn[30], 0}, {n - 1, te[n], tn[n], 0}};
  const auto r = adjust_traverse(steps, 0, 0, known);
  for (std::size_t k = 0; k < known.size(); ++k) EXPECT_LT(r.residual_m[k], 1e-3) << k;
  EXPECT_NEAR(r.e[30], te[30], 1e-3);
  EXPECT_NEAR(r.n[30], tn[30], 1e-3);
  EXPECT_NEAR(r.e[n], te[n], 1e-3);
  EXPECT_NEAR(r.n[n], tn[n], 1e-3);
  EXPECT_EQ(r.redundancy, 4);

  // A hard point splits the walk: the first half adjusts as if it ended there.
  const std::vector<Step> first(steps.begin(), steps.begin() + 30);
  const auto h = adjust_traverse(first, 0, 0, {{-1, 0, 0, 0}, {29, te[30], tn[30], 0}});
  for (std::size_t k = 0; k <= 30; k += 5) {
    EXPECT_NEAR(r.e[k], h.e[k], 1e-5) << k;
    EXPECT_NEAR(r.n[k], h.n[k], 1e-5) << k;
  }
  // Between known points the adjusted walk is much closer to the truth than the observed one,
  // though not exact: the correction grows linearly along the path while the bias acts on the
  // chord of a 60° arc (radius 20 m), so about |1.04·R(2.5°) − I| · sagitta 2.7 m ≈ 0.16 m stays.
  Traverse obs;
  for (std::size_t i = 0; i < 45; ++i)
    obs.add({steps[i].length_m, 0, steps[i].azimuth_deg * kDeg, 0});
  const double before = std::hypot(obs.e - te[45], obs.n - tn[45]);
  const double after = std::hypot(r.e[45] - te[45], r.n[45] - tn[45]);
  EXPECT_LT(after, before / 4);  // 0.28 m vs 1.70 m
}

TEST(AdjustmentSeveralKnownPoints, FreeStartFollowsTheOthers) {
  // No known start: two known points translate and turn nothing else; the start is carried.
  const auto steps = straight(20, 1.0, 0.05, 90.0, 2.0);
  const auto r = adjust_traverse(steps, 0, 0, {{4, 105.0, 200.0, 0}, {19, 120.0, 200.0, 0}});
  EXPECT_NEAR(r.e[0], 100.0, 1e-6);  // observed traverse fits exactly: just translated
  EXPECT_NEAR(r.n[0], 200.0, 1e-6);
  EXPECT_NEAR(r.chi_square, 0.0, 1e-9);
  // The start is extrapolated five steps back from the first known point: its covariance is
  // the sum of five steps' (more than a summit between the two known points).
  EXPECT_GT(r.var_n[0], r.var_n[12]);
}

TEST(AdjustmentSingleKnownPoint, StartOnlyReturnsTheInputTraverse) {
  std::vector<Step> steps;
  Traverse t;
  for (int i = 0; i < 40; ++i) {
    steps.push_back(make_step(0.6 + 0.01 * i, 0.03, 7.0 * i, 1.5));
    t.add({steps.back().length_m, 0.03, steps.back().azimuth_deg * kDeg, 1.5 * kDeg});
    t.store(steps.back());
  }
  for (const auto& known : {std::vector<KnownPoint>{{-1, 0, 0, 0}}, std::vector<KnownPoint>{}}) {
    const auto r = adjust_traverse(steps, 0, 0, known);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(r.redundancy, 0);
    EXPECT_DOUBLE_EQ(r.variance_factor, 1.0);
    EXPECT_EQ(r.e[0], 0.0);
    EXPECT_EQ(r.n[0], 0.0);
    for (std::size_t i = 0; i < steps.size(); ++i) {
      EXPECT_EQ(r.e[i + 1], steps[i].e_m) << i;
      EXPECT_EQ(r.n[i + 1], steps[i].n_m) << i;
      EXPECT_NEAR(r.length_m[i], steps[i].length_m, 1e-12);
      EXPECT_NEAR(r.azimuth_rad[i], steps[i].azimuth_deg * kDeg, 1e-12);
      // The propagation law again, plus the floors: (0.1 mm)² for the start, per step.
      const double floors = 1e-8 * (static_cast<double>(i) + 2.0);
      EXPECT_NEAR(r.var_e[i + 1] - floors, steps[i].var_e, 1e-12) << i;
      EXPECT_NEAR(r.var_n[i + 1] - floors, steps[i].var_n, 1e-12) << i;
      EXPECT_NEAR(r.cov_en[i + 1], steps[i].cov_en, 1e-10) << i;
    }
  }
}

TEST(AdjustmentSingleKnownPoint, EndOnlyTranslatesTheTraverse) {
  const auto steps = straight(10, 0.8, 0.05, 45.0, 2.0);
  const auto r = adjust_traverse(steps, 0, 0, {{9, 500.0, -300.0, 0.5}});
  EXPECT_NEAR(r.e[10], 500.0, 1e-12);
  EXPECT_NEAR(r.n[10], -300.0, 1e-12);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_NEAR(r.length_m[i], 0.8, 1e-12);
    EXPECT_NEAR(r.azimuth_rad[i], 45 * kDeg, 1e-12);
  }
  // The start, ten steps back from a point known to 0.5 m: 0.25 m² plus ten steps' variance.
  const auto c = step_covariance(0.8, 0.05, 45 * kDeg, 2 * kDeg);
  EXPECT_NEAR(r.var_e[0], 0.25 + 10 * c.ee, 1e-9);
  EXPECT_NEAR(r.cov_en[0], 10 * c.en, 1e-9);
}

TEST(AdjustmentKnownPointSigma, LargeSigmaBarelyPulls) {
  // 50 steps north, σα = 2°: the chain's transverse variance at the end is T = 50·(0.75·σα)².
  // A known end 1 m east with σ pulls the end by T/(T + σ²) of the misclosure.
  const auto steps = straight(50, 0.75, 0.05, 0.0, 2.0);
  const double t = 50 * (std::pow(0.75 * 2 * kDeg, 2) + 1e-8);
  for (double sigma : {100.0, 0.1}) {
    const auto r = adjust_traverse(steps, 0, 0, {{-1, 0, 0, 0}, {49, 1.0, 37.5, sigma}});
    const double pulled = t / (t + sigma * sigma);
    EXPECT_NEAR(r.e[50], pulled, 0.01 * pulled) << sigma;
    EXPECT_NEAR(r.residual_e_m[1], pulled - 1.0, 0.01) << sigma;
  }
  const auto far = adjust_traverse(steps, 0, 0, {{-1, 0, 0, 0}, {49, 1.0, 37.5, 100.0}});
  EXPECT_LT(far.e[50], 1e-5);  // 3.4 µm
}

TEST(AdjustmentFloors, ZeroSigmaStepsAndKnownPointsStayFinite) {
  // Perfect steps between hard points contradict each other; every step is held by the same
  // floors, so the 1 m misclosure is shared equally (the hard ends, held to 0.1 mm, give a
  // little too) and nothing is singular. By symmetry the midpoint moves by half.
  const auto steps = straight(10, 1.0, 0.0, 0.0, 0.0);
  const auto r = adjust_traverse(steps, 0, 0, {{-1, 0, 0, 0}, {9, 1.0, 10.0, 0}});
  for (std::size_t k = 0; k <= 10; ++k) {
    EXPECT_TRUE(std::isfinite(r.var_e[k]));
    EXPECT_GT(r.var_e[k] + 1e-30, 0.0);
  }
  EXPECT_NEAR(r.e[5], 0.5, 1e-6);
  EXPECT_GT(r.e[10], 0.9);
  // A zero-length step (standing still) has no azimuth to speak of; the walk still adjusts.
  auto still = straight(10, 0.7, 0.05, 0.0, 2.0);
  still[4].length_m = 0.0;
  const auto s = adjust_traverse(still, 0, 0, {{-1, 0, 0, 0}, {9, 0.2, 6.3, 0}});
  EXPECT_LT(s.residual_m[1], 1e-3);
  EXPECT_TRUE(std::isfinite(s.var_e[5]));
}

TEST(AdjustmentInput, RejectsBadKnownPoints) {
  const auto steps = straight(5, 0.7, 0.05, 0.0, 2.0);
  EXPECT_THROW(adjust_traverse(steps, 0, 0, {{5, 0, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(adjust_traverse(steps, 0, 0, {{-2, 0, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(adjust_traverse(steps, 0, 0, {{2, 0, 0, -1}}), std::invalid_argument);
}

TEST(AdjustmentApply, WritesSummitsBackIntoTheSteps) {
  auto steps = straight(100, 0.75, 0.05, 0.0, 2.0);
  const auto r = adjust_traverse(steps, 0, 0, {{-1, 0, 0, 0}, {99, 2.0, 75.0, 0}});
  apply_adjustment(steps, r);
  EXPECT_EQ(steps[49].e_m, r.e[50]);
  EXPECT_EQ(steps[49].var_n, r.var_n[50]);
  EXPECT_NEAR(steps[49].azimuth_deg, std::atan2(0.02, 0.75) / kDeg, 1e-5);
  EXPECT_NEAR(steps[99].e_m, 2.0, 1e-3);
  EXPECT_DOUBLE_EQ(steps[0].sigma_azimuth_deg, 2.0);
}

TEST(AdjustmentMonteCarlo, PosteriorCovarianceMatchesTheScatter) {
  // 20 steps on a curve, start hard, end known to 5 cm. Noisy lengths, azimuths and end point;
  // the scatter of summit 10 about the truth must match the reported covariance.
  constexpr int n = 20, runs = 4000;
  const double d = 0.7, sd = 0.05, sa_deg = 3.0, sk = 0.05;
  std::vector<double> az(n);
  double te = 0, tn = 0;
  for (int i = 0; i < n; ++i) {
    az[static_cast<std::size_t>(i)] = 10.0 * i;
    te += d * std::sin(10.0 * i * kDeg);
    tn += d * std::cos(10.0 * i * kDeg);
  }
  std::vector<Step> truth;
  for (int i = 0; i < n; ++i)
    truth.push_back(make_step(d, sd, az[static_cast<std::size_t>(i)], sa_deg));
  const auto ref = adjust_traverse(truth, 0, 0, {{-1, 0, 0, 0}, {n - 1, te, tn, sk}});
  const double mid_e = ref.e[10], mid_n = ref.n[10];  // the truth (no noise: nothing moves)

  testing::Normal z{12345};
  double see = 0, snn = 0, sen = 0, me = 0, mn = 0, vf = 0;
  for (int run = 0; run < runs; ++run) {
    std::vector<Step> noisy = truth;
    for (Step& s : noisy) {
      s.length_m += sd * z();
      s.azimuth_deg += sa_deg * z();
    }
    const auto r =
        adjust_traverse(noisy, 0, 0, {{-1, 0, 0, 0}, {n - 1, te + sk * z(), tn + sk * z(), sk}});
    const double de = r.e[10] - mid_e, dn = r.n[10] - mid_n;
    see += de * de;
    snn += dn * dn;
    sen += de * dn;
    me += de;
    mn += dn;
    vf += r.variance_factor;
  }
  see /= runs;
  snn /= runs;
  sen /= runs;
  EXPECT_NEAR(see, ref.var_e[10], 0.15 * ref.var_e[10]);
  EXPECT_NEAR(snn, ref.var_n[10], 0.15 * ref.var_n[10]);
  EXPECT_NEAR(sen, ref.cov_en[10], 0.15 * std::sqrt(ref.var_e[10] * ref.var_n[10]));
  EXPECT_NEAR(me / runs, 0.0, 4 * std::sqrt(ref.var_e[10] / runs));
  EXPECT_NEAR(mn / runs, 0.0, 4 * std::sqrt(ref.var_n[10] / runs));
  EXPECT_NEAR(vf / runs, 1.0, 0.1);  // E[χ²] = redundancy

  // The adjustment helped: the summit is better known than by propagation from the start.
  Traverse open;
  for (int i = 0; i < 10; ++i)
    open.add({d, sd, az[static_cast<std::size_t>(i)] * kDeg, sa_deg * kDeg});
  EXPECT_LT(ref.var_e[10] + ref.var_n[10], open.var_e + open.var_n);
}

TEST(AdjustmentTiming, TenThousandStepsFiveKnownPoints) {
  // Prints the time only; the figure depends on the machine.
  constexpr int n = 10000;
  std::vector<Step> steps;
  testing::Normal z{7};
  std::vector<double> te(1, 0.0), tn(1, 0.0);
  double heading = 0;
  for (int i = 0; i < n; ++i) {
    heading += 5.0 * z();
    const double d = 0.7 + 0.05 * z();
    te.push_back(te.back() + d * std::sin(heading * kDeg));
    tn.push_back(tn.back() + d * std::cos(heading * kDeg));
    steps.push_back(make_step(d + 0.05 * z(), 0.05, heading + 2.0 + 2.0 * z(), 2.0));
  }
  std::vector<KnownPoint> known;
  for (int k : {-1, 2499, 4999, 7499, 9999})
    known.push_back(
        {k, te[static_cast<std::size_t>(k + 1)], tn[static_cast<std::size_t>(k + 1)], 0.0});
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = adjust_traverse(steps, 0, 0, known);
  const auto t1 = std::chrono::steady_clock::now();
  std::printf("[ timing   ] 10000 steps, 5 known points: %.2f ms, %d iterations\n",
              std::chrono::duration<double, std::milli>(t1 - t0).count(), r.iterations);
  for (std::size_t k = 0; k < known.size(); ++k) EXPECT_LT(r.residual_m[k], 1e-3) << k;
}

}  // namespace
}  // namespace traverse::engine
