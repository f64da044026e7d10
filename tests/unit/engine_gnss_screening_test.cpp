#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/gnss_screening.hpp"
#include "test_normal.hpp"

namespace traverse::engine {
namespace {

LocalFix fix_at(double t, double e, double n, double h = 5.0) {
  return {t, e, n, h, kNaN};
}

DrState dr_at(double e, double n, double var) {
  return {e, n, var, var, 0.0, true};
}

TEST(GnssScreening, ReasonsHaveNames) {
  EXPECT_EQ(to_string(FixReason::accepted), "accepted");
  EXPECT_EQ(to_string(FixReason::reacquired), "accepted (re-acquired)");
  EXPECT_EQ(to_string(FixReason::accuracy), "accuracy");
  EXPECT_EQ(to_string(FixReason::duplicate), "duplicate");
  EXPECT_EQ(to_string(FixReason::frozen), "frozen");
  EXPECT_EQ(to_string(FixReason::speed), "speed");
  EXPECT_EQ(to_string(FixReason::jump), "jump");
  EXPECT_EQ(to_string(FixReason::innovation), "innovation");
}

TEST(GnssScreening, PoorOrMissingAccuracyIsRejected) {
  GnssScreener s;
  const DrState none{};
  for (double h : std::vector<double>{kNaN, INFINITY, 0.0, -3.0, 15.01, 748.0}) {
    const FixVerdict v = s.screen(fix_at(1, 0, 0, h), none);
    EXPECT_FALSE(v.accepted) << h;
    EXPECT_EQ(v.reason, FixReason::accuracy) << h;
  }
  EXPECT_EQ(s.screen(fix_at(1, kNaN, 0, 5), none).reason, FixReason::accuracy);
  const FixVerdict ok = s.screen(fix_at(1, 0, 0, 15.0), none);  // the limit itself is kept
  EXPECT_TRUE(ok.accepted);
  EXPECT_EQ(ok.reason, FixReason::accepted);
}

// As in the IPIN GetSensorData logs: each fix twice, 1–80 ms apart, same UTC and position.
TEST(GnssScreening, TheSecondRecordOfAnEpochIsADuplicate) {
  GnssScreener s;
  const DrState none{};
  EXPECT_TRUE(s.screen(fix_at(0.9633, 10, 20), none).accepted);
  EXPECT_EQ(s.screen(fix_at(0.9732, 10, 20), none).reason, FixReason::duplicate);
  EXPECT_EQ(s.screen(fix_at(0.9633, 10, 20), none).reason, FixReason::duplicate);  // same t
  EXPECT_EQ(s.screen(fix_at(0.5, 11, 21), none).reason, FixReason::duplicate);     // older
  // Standing still: the next epoch at the same position is a new fix.
  EXPECT_TRUE(s.screen(fix_at(1.9308, 10, 20), none).accepted);
  // Another provider 0.27 s later at another place is no duplicate (it is judged on).
  EXPECT_NE(s.screen(fix_at(2.2, 13, 20), none).reason, FixReason::duplicate);
}

// Indoors (IPIN 2023 trial 23) the receiver repeats one position for a minute while the walker
// goes on: once dead reckoning has walked a metre from where the position last changed, the
// repeats are frozen. Standing still, the same position is a good fix.
TEST(GnssScreening, ARepeatedPositionWhileWalkingIsFrozen) {
  GnssScreener s;
  double var = 1.0;
  // Standing: DR stays, the fixes stay; all accepted.
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(s.screen(fix_at(i, 0.05 * (i % 2), 0), dr_at(0, 0, var)).accepted) << i;
  // Walking slowly (0.6 m/s) while the position does not change: the first repeats are kept
  // (DR has not gone a metre yet), then frozen.
  EXPECT_TRUE(s.screen(fix_at(5, 0, 0), dr_at(0.6, 0, var)).accepted);
  EXPECT_EQ(s.screen(fix_at(6, 0, 0), dr_at(1.2, 0, var)).reason, FixReason::frozen);
  EXPECT_EQ(s.screen(fix_at(7, 0.1, 0), dr_at(1.8, 0, var)).reason, FixReason::frozen);
  // A position update moves DR onto the fixes: the walk since the run began still counts.
  s.dr_updated(dr_at(1.0, 0, var));
  EXPECT_EQ(s.screen(fix_at(8, 0.1, 0), dr_at(1.6, 0, var)).reason, FixReason::frozen);
  // The receiver moves again: a new position is judged as any other.
  EXPECT_TRUE(s.screen(fix_at(9, 2.0, 0), dr_at(2.2, 0, var)).accepted);
}

TEST(GnssScreening, ImpliedSpeedBeyondAWalkerIsRejectedWithoutATrack) {
  GnssScreener s;
  const DrState none{};
  ASSERT_TRUE(s.screen(fix_at(0, 0, 0), none).accepted);
  // Allowed in 2 s: 3 m/s · 2 s + 2 · √(5² + 5²) = 6 + 14.14 = 20.14 m.
  EXPECT_EQ(s.screen(fix_at(2, 20.5, 0), none).reason, FixReason::speed);
  EXPECT_TRUE(s.screen(fix_at(3, 19.5, 0), none).accepted);  // 3 s: 23.14 m allowed
  LocalFix fast = fix_at(4, 20, 0);
  fast.speed_m_s = 6.0;  // the receiver's own (Doppler) speed
  EXPECT_EQ(s.screen(fast, none).reason, FixReason::speed);
}

// Without DR the track is a constant-velocity line through the recent fixes. Five exact fixes
// at t = 0…4 moving east at 1.2 m/s; at t = 7 the prediction is e = 8.4 with, for h = 4,
// v = 16 + 16 (1/5 + (7 − 2)²/10) = 59.2 m²: the gate is √(9.21 · 59.2) = 23.35 m; it widens
// as the line is carried further (26.6 m at t = 8, 30.0 m at t = 9).
TEST(GnssScreening, AFixOffTheTrackIsAJump) {
  GnssScreener s;
  const DrState none{};
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(s.screen(fix_at(i, 1.2 * i, 0, 4), none).accepted);
  EXPECT_EQ(s.screen(fix_at(7, 8.4, 24.0, 4), none).reason, FixReason::jump);
  EXPECT_EQ(s.screen(fix_at(8, 9.6, 27.0, 4), none).reason, FixReason::jump);
  EXPECT_TRUE(s.screen(fix_at(9, 10.8, 29.0, 4), none).accepted);
}

// A walker east at 1.3 m/s, DR exact and position-updated by every accepted fix (as the engine
// would), fixes with 3 m noise reporting 5 m; 30 m of multipath north for 20 s.
TEST(GnssScreening, MultipathEpisodeIsRejectedAndNotReacquired) {
  GnssScreener s;
  testing::Normal noise{42};
  double dr_e = 0, dr_n = 0, var = 1.0;
  int good_accepted = 0, good = 0;
  for (int t = 0; t < 150; ++t) {
    const double truth_e = 1.3 * t, truth_n = 0;
    if (t > 0) {  // DR follows the truth with a small random error between fixes
      dr_e += 1.3 + 0.05 * noise();
      dr_n += 0.05 * noise();
      var += 0.004 * 2;  // two steps a second
    }
    const bool multipath = t >= 60 && t < 80;
    const LocalFix f =
        fix_at(t, truth_e + 3 * noise(), truth_n + 3 * noise() + (multipath ? 30 : 0));
    const FixVerdict v = s.screen(f, dr_at(dr_e, dr_n, var));
    if (multipath) {
      EXPECT_FALSE(v.accepted) << "t = " << t;
      EXPECT_TRUE(v.reason == FixReason::jump || v.reason == FixReason::innovation)
          << "t = " << t << ": " << to_string(v.reason);
    } else if (t > 5) {
      ++good;
      good_accepted += v.accepted;
      EXPECT_NE(v.reason, FixReason::reacquired) << "t = " << t;
    }
    if (v.accepted) {  // the caller's position update, and telling the screener about it
      const double k = var / (var + 25.0);
      dr_e += k * (f.e_m - dr_e);
      dr_n += k * (f.n_m - dr_n);
      var *= 1 - k;
      s.dr_updated(dr_at(dr_e, dr_n, var));
    }
  }
  EXPECT_GE(good_accepted, good * 95 / 100);
}

// DR drifts 60 m north during a 2-minute GNSS gap while believing itself within 4 m: the
// returning fixes fail the innovation test but agree with each other; the fifth is believed.
TEST(GnssScreening, ReacquiresAfterDeadReckoningDrift) {
  GnssScreener s;
  testing::Normal noise{7};
  std::vector<FixReason> after_gap;
  double dr_shift = 0;  // the caller moves DR onto the fixes at t = 230
  for (int t = 0; t < 260; ++t) {
    const double truth_e = 1.3 * t;
    const double drift_n = t < 60 ? 0.0 : std::min(60.0, 0.5 * (t - 60));
    const DrState dr = dr_at(truth_e, drift_n + dr_shift, 1.0 + 0.06 * t);
    if (t >= 60 && t < 180) continue;  // indoors: no fixes
    const LocalFix f = fix_at(t, truth_e + 3 * noise(), 3 * noise());
    const FixVerdict v = s.screen(f, dr);
    if (t < 60) {
      EXPECT_TRUE(v.accepted) << "t = " << t;
      continue;
    }
    after_gap.push_back(v.reason);
    if (t == 184) {
      ASSERT_TRUE(s.has_dr_offset());
      EXPECT_NEAR(s.dr_offset_n(), -60.0, 5.0);  // the mean of 5 fixes: σ 1.3 m
      EXPECT_NEAR(s.dr_offset_e(), 0.0, 5.0);
    }
    if (t == 230) {  // a position update by the caller: DR is the truth again
      dr_shift = -60.0;
      s.dr_updated(dr_at(truth_e, 0.0, 1.0));
      EXPECT_NEAR(s.dr_offset_n(), 0.0, 4.0);
    }
  }
  ASSERT_EQ(after_gap.size(), 80u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(after_gap[i], FixReason::innovation) << i;
  EXPECT_EQ(after_gap[4], FixReason::reacquired);
  int accepted = 0;
  for (std::size_t i = 5; i < after_gap.size(); ++i)
    accepted += after_gap[i] == FixReason::accepted;
  EXPECT_GE(accepted, 73);          // of 75
  EXPECT_FALSE(s.has_dr_offset());  // DR agreed again by itself after the update
}

}  // namespace
}  // namespace traverse::engine
