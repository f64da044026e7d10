#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "engine/gnss_adaptation.hpp"
#include "engine/gnss_screening.hpp"
#include "engine/step_length.hpp"
#include "test_normal.hpp"

namespace traverse::engine {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Leg {
  double length_m, azimuth_deg;  // true
};

// A synthetic walk: true steps a + b·f along the legs; DR uses the adaptation's current model
// and azimuths short of the true ones by `offset_deg` (+ `drift_deg_s` per second: a gyroscope
// the still periods left a bias in, without a compass); a fix every second, the truth plus
// Gaussian noise, optionally displaced (multipath), optionally screened first.
struct Walk {
  std::vector<Leg> legs;
  double a = 0.3, b = 0.25;
  std::function<double(int)> frequency = [](int) { return 1.8; };
  double offset_deg = 0, drift_deg_s = 0;
  double fix_sigma_m = 3, h_acc_m = 5;
  std::uint64_t seed = 1;
  std::function<double(double)> displaced_n = [](double) { return 0.0; };

  struct Result {
    int fixes = 0, accepted = 0, rejected_displaced = 0, displaced = 0;
  };

  Result run(GnssAdaptation& adapt, GnssScreener* screener = nullptr) const {
    testing::Normal noise{seed};
    Result r;
    double t = 0, e = 0, n = 0;  // truth at the last foot strike
    double dr_e = 0, dr_n = 0, dr_var = 1.0;
    double next_fix = 1.0;
    int index = 0;
    for (const Leg& leg : legs) {
      const double az = leg.azimuth_deg * kDeg;
      for (double done = 0; done < leg.length_m; ++index) {
        const double f = frequency(index);
        const double length = a + b * f;
        const double t1 = t + 1.0 / f;
        const double e1 = e + length * std::sin(az), n1 = n + length * std::cos(az);
        // The fixes during this step, before the step is decided.
        for (; next_fix <= t1; next_fix += 1.0) {
          const double w = (next_fix - t) * f;
          const double dn = displaced_n(next_fix);
          LocalFix fix{next_fix, e + w * (e1 - e) + fix_sigma_m * noise(),
                       n + w * (n1 - n) + fix_sigma_m * noise() + dn, h_acc_m, kNaN};
          ++r.fixes;
          if (dn != 0) ++r.displaced;
          bool accepted = true;
          if (screener) {
            const FixVerdict v = screener->screen(fix, {dr_e, dr_n, dr_var, dr_var, 0, true});
            accepted = v.accepted;
            if (accepted) {  // position update
              const double k = dr_var / (dr_var + h_acc_m * h_acc_m);
              dr_e += k * (fix.e_m - dr_e);
              dr_n += k * (fix.n_m - dr_n);
              dr_var *= 1 - k;
              screener->dr_updated({dr_e, dr_n, dr_var, dr_var, 0, true});
            }
          }
          if (!accepted && dn != 0) ++r.rejected_displaced;
          if (accepted) {
            ++r.accepted;
            adapt.on_fix(fix);
          }
        }
        // The caller's step: the current estimates applied in real time.
        const double used = step_length(adapt.step_model(), f).length_m;
        const double raw_az = az - (offset_deg + drift_deg_s * t1) * kDeg;
        const double used_az = raw_az + adapt.heading_correction_rad(t1);
        dr_e += used * std::sin(used_az);
        dr_n += used * std::cos(used_az);
        dr_var += 0.004;
        adapt.on_step({t1, f, used, raw_az});
        t = t1;
        e = e1;
        n = n1;
        done += length;
      }
    }
    return r;
  }
};

// What DR assumes: 0.70 m at 1.8 Hz with the default slope.
StepModel dr_model() {
  return {0.70 - 0.3325 * 1.8, 0.3325, 0.18};
}

double length_at(const StepModel& m, double f) {
  return m.a_m + m.b_m_per_hz * f;
}

TEST(GnssAdaptation, StraightWalkLearnsTheStepLength) {
  GnssAdaptation adapt;
  adapt.initialise(dr_model());
  Walk walk;
  walk.legs = {{300, 75}};
  walk.a = 0.75 - 0.25 * 1.8;  // 0.75 m at 1.8 Hz
  walk.run(adapt);
  const double l = length_at(adapt.step_model(), 1.8);
  EXPECT_NEAR(l, 0.75, 0.02 * 0.75);
  EXPECT_GE(adapt.counts().length_updates, 4);  // 50 m baselines along 300 m
  EXPECT_EQ(adapt.counts().length_outliers, 0);
  // Only a + 1.8 b is seen at a single frequency: its σ is small, a's and b's are not.
  const StepModelEstimate est = adapt.export_step_model();
  const double var_l = est.var_a + 3.24 * est.var_b + 3.6 * est.cov_ab;
  EXPECT_LT(std::sqrt(var_l), 0.05);
  EXPECT_GT(std::sqrt(est.var_b), 0.05);
}

// Frequencies in blocks of 30 steps, 1.5–2.1 Hz, along 1.2 km with two turns.
TEST(GnssAdaptation, VaryingFrequenciesSeparateInterceptAndSlope) {
  GnssAdaptation adapt;
  // The synthetic fixes' errors are white and exactly as reported: say so.
  adapt.settings.fix_error_correlation = 0;
  adapt.settings.length_model_fraction = 0;       // and DR's path is exact
  adapt.initialise(seed_step_model(kNaN, kNaN));  // a = 0.128, b = 0.3325
  Walk walk;
  walk.legs = {{600, 20}, {600, 110}, {600, 200}};
  walk.fix_sigma_m = 2;
  walk.h_acc_m = 2;
  walk.frequency = [](int i) {
    static const double levels[] = {1.5, 1.95, 1.65, 2.1, 1.8, 1.55, 2.05, 1.7};
    return levels[(i / 150) % 8];
  };
  walk.run(adapt);
  const StepModelEstimate est = adapt.export_step_model();
  EXPECT_NEAR(est.model.a_m, 0.30, 0.06);
  EXPECT_NEAR(est.model.b_m_per_hz, 0.25, 0.03);
  EXPECT_NEAR(length_at(est.model, 1.8), 0.75, 0.01);
  EXPECT_LT(std::sqrt(est.var_b), 0.03);
  EXPECT_GE(adapt.counts().length_updates, 15);
}

TEST(GnssAdaptation, HeadingOffsetFromNoisyFixes) {
  GnssAdaptation adapt;
  adapt.initialise(dr_model());
  Walk walk;
  walk.legs = {{200, 30}, {200, 120}};
  walk.a = dr_model().a_m;
  walk.b = dr_model().b_m_per_hz;
  walk.offset_deg = 7.0;
  walk.fix_sigma_m = 5;
  walk.h_acc_m = 5;
  walk.seed = 3;
  walk.run(adapt);
  EXPECT_NEAR(adapt.heading_offset_rad() / kDeg, 7.0, 1.5);
  EXPECT_LT(adapt.heading_offset_sigma_rad() / kDeg, 5.0);
  EXPECT_GE(adapt.counts().heading_updates, 5);  // 50 m baselines, none across the turn
}

TEST(GnssAdaptation, WithoutACompassNorthAndTheDriftComeFromTheBaselines) {
  // DR's azimuth is 120° off at the start (aligned to nothing) and drifts 0.05°/s; rounds of a
  // 300 m × 200 m block for 40 minutes.
  GnssAdaptation adapt;
  adapt.initialise(dr_model());
  adapt.heading_unknown();
  Walk walk;
  for (int round = 0; round < 4; ++round)
    for (const Leg leg : {Leg{300, 0}, Leg{200, 90}, Leg{300, 180}, Leg{200, 270}})
      walk.legs.push_back(leg);
  walk.a = dr_model().a_m;
  walk.b = dr_model().b_m_per_hz;
  walk.offset_deg = 120.0;
  walk.drift_deg_s = 0.05;
  walk.seed = 5;
  walk.run(adapt);
  const double t_end = 4000 / 0.70 / 1.8;  // 4 km of 0.70 m steps at 1.8 Hz
  EXPECT_GE(adapt.counts().heading_updates, 40);
  EXPECT_EQ(adapt.counts().heading_outliers, 0);
  EXPECT_NEAR(adapt.heading_drift_rad_s() / kDeg, 0.05, 0.005);
  EXPECT_LT(adapt.heading_drift_sigma_rad_s() / kDeg, 0.005);
  // What the last step gets: the offset there, 120 + 0.05 t.
  EXPECT_NEAR(adapt.heading_correction_rad(t_end) / kDeg, 120.0 + 0.05 * t_end, 2.0);
  EXPECT_LT(adapt.heading_correction_sigma_rad(t_end) / kDeg, 4.0);  // the walks widen it
}

TEST(GnssAdaptation, WithACompassTheOffsetDoesNotDrift) {
  // A constant 5° offset with the heading known to the prior's 15° (a compass): there is no
  // drift state, so the offset alone is learnt and the correction is the same at any time.
  GnssAdaptation adapt;
  adapt.initialise(dr_model());
  Walk walk;
  walk.legs = {{300, 0}, {200, 90}, {300, 180}};
  walk.a = dr_model().a_m;
  walk.b = dr_model().b_m_per_hz;
  walk.offset_deg = 5.0;
  walk.run(adapt);
  EXPECT_EQ(adapt.heading_drift_rad_s(), 0.0);
  EXPECT_EQ(adapt.heading_drift_sigma_rad_s(), 0.0);
  EXPECT_NEAR(adapt.heading_offset_rad() / kDeg, 5.0, 1.5);
  EXPECT_DOUBLE_EQ(adapt.heading_correction_rad(1e4), adapt.heading_offset_rad());
}

// Multipath: every fix 30 m north for 20 s. Screened, it is rejected and the estimates are those
// of a clean walk; unscreened, the adaptation's own gate keeps the estimates within tolerance.
TEST(GnssAdaptation, MultipathDoesNotMoveTheEstimates) {
  Walk walk;
  walk.legs = {{450, 75}};
  walk.a = 0.75 - 0.25 * 1.8;
  walk.offset_deg = 4.0;
  GnssAdaptation clean;
  clean.initialise(dr_model());
  walk.run(clean);

  walk.displaced_n = [](double t) { return t >= 140 && t < 160 ? 30.0 : 0.0; };
  GnssAdaptation screened;
  screened.initialise(dr_model());
  GnssScreener screener;
  const Walk::Result r = walk.run(screened, &screener);
  EXPECT_EQ(r.displaced, 20);
  EXPECT_EQ(r.rejected_displaced, 20);
  EXPECT_GE(r.accepted, (r.fixes - 20) * 95 / 100);
  EXPECT_NEAR(length_at(screened.step_model(), 1.8), 0.75, 0.02 * 0.75);
  EXPECT_NEAR(screened.heading_offset_rad() / kDeg, clean.heading_offset_rad() / kDeg, 1.0);

  GnssAdaptation unscreened;
  unscreened.initialise(dr_model());
  walk.run(unscreened);
  EXPECT_GE(unscreened.counts().length_outliers + unscreened.counts().heading_outliers, 1);
  EXPECT_NEAR(length_at(unscreened.step_model(), 1.8), 0.75, 0.02 * 0.75);
  EXPECT_NEAR(unscreened.heading_offset_rad() / kDeg, 4.0, 2.5);
}

TEST(GnssAdaptation, TurnsAndPoorFixesGiveNoObservation) {
  // A zigzag, 90° every 12 m: never straight over 25 m.
  GnssAdaptation zig;
  zig.initialise(dr_model());
  Walk walk;
  for (int i = 0; i < 20; ++i) walk.legs.push_back({12, i % 2 ? 0.0 : 90.0});
  walk.run(zig);
  EXPECT_EQ(zig.counts().length_updates, 0);
  EXPECT_GE(zig.counts().turned, 3);
  EXPECT_EQ(zig.step_model().a_m, dr_model().a_m);

  // 15 m fixes: the endpoints' √(2 · 225 · 0.55) = 15.7 m needs a 63 m baseline; 60 m is short.
  GnssAdaptation poor;
  poor.initialise(dr_model());
  Walk straight;
  straight.legs = {{60, 0}};
  straight.h_acc_m = 15;
  straight.fix_sigma_m = 5;
  straight.run(poor);
  EXPECT_EQ(poor.counts().length_updates, 0);
  EXPECT_EQ(poor.heading_offset_rad(), 0.0);
}

TEST(GnssAdaptation, TheModelIsCarriedToTheNextSession) {
  Walk walk;
  walk.legs = {{300, 75}};
  walk.a = 0.75 - 0.25 * 1.8;
  GnssAdaptation first;
  first.initialise(dr_model());
  walk.run(first);
  const StepModelEstimate carried = first.export_step_model();
  EXPECT_EQ(carried.observations, first.counts().length_updates);
  EXPECT_GT(carried.distance_m, 190.0);

  GnssAdaptation second;
  second.import_step_model(carried);
  EXPECT_EQ(second.step_model().a_m, carried.model.a_m);
  EXPECT_EQ(second.step_model().b_m_per_hz, carried.model.b_m_per_hz);
  const StepModelEstimate widened = second.export_step_model();
  EXPECT_NEAR(widened.var_a, carried.var_a + 0.02 * 0.02, 1e-12);
  EXPECT_NEAR(widened.var_b, carried.var_b + 0.01 * 0.01, 1e-12);
  // The next session starts right and stays right; its certainty keeps growing.
  walk.seed = 9;
  walk.run(second);
  EXPECT_NEAR(length_at(second.step_model(), 1.8), 0.75, 0.01 * 0.75);
  EXPECT_GT(second.export_step_model().observations, carried.observations);
}

}  // namespace
}  // namespace traverse::engine
