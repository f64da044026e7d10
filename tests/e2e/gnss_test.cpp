// GNSS in the engine (seed §5): every fix screened and kept with its reason, accepted fixes
// update the position in real time and teach the walker's step model and the heading offset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "sim/simulator.hpp"
#include "tests/sim_truth.hpp"

namespace {

using traverse::testing::mean_azimuth_error;

// How far a spoilt stretch of fixes moved the walk, at worst: the same steps, side by side.
double worst_shift(const traverse::engine::Reconstruction& clean,
                   const traverse::engine::Reconstruction& spoilt) {
  EXPECT_EQ(clean.steps.size(), spoilt.steps.size());
  double worst = 0;
  for (std::size_t i = 0; i < std::min(clean.steps.size(), spoilt.steps.size()); ++i)
    worst = std::max(worst, std::hypot(clean.steps[i].e_m - spoilt.steps[i].e_m,
                                       clean.steps[i].n_m - spoilt.steps[i].n_m));
  return worst;
}

}  // namespace

TEST(Gnss, EveryFixIsKeptWithItsVerdict) {
  const auto sim = traverse::sim::simulate("straight");
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  ASSERT_EQ(r.fixes.size(), s.gnss.t.size());  // none dropped
  int accepted = 0;
  for (const auto& f : r.fixes) {
    EXPECT_FALSE(f.reason.empty());
    accepted += f.accepted;
    if (f.accepted) {
      EXPECT_TRUE(f.reason.rfind("accepted", 0) == 0) << f.reason;
    }
  }
  EXPECT_GT(accepted, 0.8 * static_cast<double>(r.fixes.size()));
  EXPECT_EQ(r.summary.fixes, static_cast<int>(r.fixes.size()));
  EXPECT_EQ(r.summary.fixes_accepted, accepted);
  EXPECT_GT(r.summary.position_updates, 0);
}

TEST(Gnss, AWrongDeclinationIsLearntAsAHeadingOffset) {
  // The walker's compass is told a declination 12° off: the dead-reckoned walk turns away from
  // the fixes, and the baselines between good fixes measure the offset.
  const auto sim = traverse::sim::simulate("straight");
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  config.calibration.declination_deg = config.declination_deg.value_or(0) + 12.0;
  const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  const double t_end = r.steps.back().t;
  const double before = mean_azimuth_error(r, sim.truth, 0),
               last = mean_azimuth_error(r, sim.truth, t_end - 20);
  std::printf(
      "heading offset %.1f ± %.1f deg from %d baselines; mean azimuth error %.1f deg "
      "over the walk, %.1f over its last 20 s\n",
      r.summary.gnss_heading_offset_deg, r.summary.gnss_heading_offset_sigma_deg,
      r.summary.heading_offset_updates, before, last);
  EXPECT_GE(r.summary.heading_offset_updates, 2);
  EXPECT_NEAR(r.summary.gnss_heading_offset_deg, -12.0, 3.0);
  EXPECT_GT(before, 5.0);  // the offset was real, and not applied before it was significant
  EXPECT_LT(last, 3.0);
}

TEST(Gnss, WithoutACompassTheBaselinesGiveNorthAndTheGyroscopesDrift) {
  // The "hour" walk (five rounds of a block, GNSS all along) with no magnetometer: the azimuth
  // is the gyroscope's, aligned to nothing, and what the still periods left of its bias turns it
  // steadily. The first baseline gives north; the later ones the drift. (Before the drift was
  // modelled, and with the offset's 15° prior gating out north, the last 15 minutes were 166°
  // off, from 10 baselines accepted of 98.)
  const auto sim = traverse::sim::simulate("hour");
  traverse::engine::Session s = sim.session;
  s.magnetometer = {};
  s.calibration.mag_offset_ut.reset();
  s.calibration.mag_soft_iron.reset();
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  const double t_end = r.steps.back().t;
  const double early = mean_azimuth_error(r, sim.truth, 120, 420),
               last = mean_azimuth_error(r, sim.truth, t_end - 900);
  std::printf(
      "heading offset %.1f ± %.1f deg, drift %.4f ± %.4f deg/s from %d baselines; mean azimuth "
      "error %.1f deg from minute 2 to 7, %.1f over the last 15 minutes\n",
      r.summary.gnss_heading_offset_deg, r.summary.gnss_heading_offset_sigma_deg,
      r.summary.gnss_heading_drift_deg_s, r.summary.gnss_heading_drift_sigma_deg_s,
      r.summary.heading_offset_updates, early, last);
  EXPECT_GE(r.summary.heading_offset_updates, 20);
  EXPECT_LT(r.summary.gnss_heading_drift_sigma_deg_s, 0.01);
  EXPECT_GT(std::abs(r.summary.gnss_heading_drift_deg_s),
            3 * r.summary.gnss_heading_drift_sigma_deg_s);  // the drift is real here
  EXPECT_LT(early, 10.0);
  EXPECT_LT(last, 4.0);
}

TEST(Gnss, StepModelIsAdaptedToTheWalker) {
  // Told a wrong height (1.40 m instead of the simulated walker's), the seeded step model is
  // short; the fixes lengthen it to within a few percent.
  const auto sim = traverse::sim::simulate("intermittent-gnss");
  traverse::engine::Session s = sim.session;
  s.subject.height_m = 1.40;
  s.subject.leg_length_m = traverse::engine::kNaN;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  const auto& m = r.summary.step_model;
  const double learnt = m.a_m + m.b_m_per_hz * 1.8;
  const double truth = sim.truth.step_a + sim.truth.step_b * 1.8;
  std::printf("step at 1.8 Hz: learnt %.3f m, true %.3f m (%d updates)\n", learnt, truth,
              r.summary.step_model_updates);
  EXPECT_EQ(to_string(r.summary.step_model_source), "adapted to GNSS");
  EXPECT_NEAR(learnt, truth, 0.05 * truth);
}

TEST(Gnss, AThirtyMetreMultipathEpisodeMovesTheWalkByLessThanTwoMetres) {
  // For 20 s the fixes are reflected 30 m to the side (with the accuracy they claim): screened
  // out as jumps, they do not pull the walk. The target: less than 2 m.
  const auto sim = traverse::sim::simulate("straight");
  traverse::engine::Session clean = sim.session;
  auto config = traverse::engine::config_for(clean);
  traverse::geo::resolve_earth_field(clean, config);
  traverse::engine::Session reflected = clean;
  int moved_fixes = 0;
  for (std::size_t i = 0; i < reflected.gnss.t.size(); ++i)
    if (reflected.gnss.t[i] >= 80 && reflected.gnss.t[i] < 100) {
      reflected.gnss.lat[i] += 30.0 / 111320.0;
      ++moved_fixes;
    }
  ASSERT_GE(moved_fixes, 15);
  for (const auto mode : {traverse::engine::Mode::realtime, traverse::engine::Mode::post}) {
    const auto a = traverse::engine::reconstruct(clean, config, mode);
    const auto b = traverse::engine::reconstruct(reflected, config, mode);
    const double worst = worst_shift(a, b);
    int rejected = 0;
    for (const auto& f : b.fixes)
      if (f.fix.t >= 80 && f.fix.t < 100 && !f.accepted) ++rejected;
    std::printf(
        "%s: multipath moved the walk by %.2f m at most; %d of %d reflected fixes "
        "rejected\n",
        mode == traverse::engine::Mode::post ? "post" : "realtime", worst, rejected, moved_fixes);
    EXPECT_LT(worst, 2.0);
    EXPECT_GE(rejected, moved_fixes - 2);
  }
}

TEST(Gnss, AReceiverStuckIndoorsDoesNotDragTheWalk) {
  // Indoors a phone's receiver may repeat one wrong position for a minute, each fix claiming
  // 12 m (IPIN 2023 trial 23). Once the walk has gone on, the repeats are frozen.
  const auto sim = traverse::sim::simulate("straight");
  traverse::engine::Session stuck = sim.session;
  std::size_t first = 0;
  int frozen = 0;
  for (std::size_t i = 0; i < stuck.gnss.t.size(); ++i) {
    if (stuck.gnss.t[i] < 80 || stuck.gnss.t[i] >= 140) continue;
    if (frozen++ == 0) first = i;
    stuck.gnss.lat[i] = sim.session.gnss.lat[first] + 8.0 / 111320.0;
    stuck.gnss.lon[i] = sim.session.gnss.lon[first];
    stuck.gnss.h_acc_m[i] = 12;
  }
  ASSERT_GE(frozen, 50);
  traverse::engine::Session clean = sim.session;
  auto config = traverse::engine::config_for(clean);
  traverse::geo::resolve_earth_field(clean, config);
  const auto a = traverse::engine::reconstruct(clean, config, traverse::engine::Mode::realtime);
  const auto b = traverse::engine::reconstruct(stuck, config, traverse::engine::Mode::realtime);
  int rejected = 0;
  for (const auto& f : b.fixes) rejected += f.fix.t > 82 && f.fix.t < 140 && f.reason == "frozen";
  const double worst = worst_shift(a, b);
  std::printf("a receiver stuck for 60 s: %d fixes frozen, the walk moved by %.2f m at most\n",
              rejected, worst);
  EXPECT_GE(rejected, frozen - 4);
  EXPECT_LT(worst, 1.5);
}

TEST(Gnss, AMinuteOfBiasedFixesCountsAsAFewNotSixty) {
  // The receiver follows the walk 8 m off for a minute, each fix claiming 12 m: every fix passes
  // the screening. Its errors are one error, not sixty: taken as independent they would add up
  // to a fix of 1.5 m and pull the walk 3.1 m of the 8; as a correlated error, 1.3 m.
  const auto sim = traverse::sim::simulate("straight");
  traverse::engine::Session biased = sim.session;
  int moved = 0;
  for (std::size_t i = 0; i < biased.gnss.t.size(); ++i) {
    if (biased.gnss.t[i] < 80 || biased.gnss.t[i] >= 140) continue;
    biased.gnss.lat[i] += 8.0 / 111320.0;
    biased.gnss.h_acc_m[i] = 12;
    ++moved;
  }
  ASSERT_GE(moved, 50);
  traverse::engine::Session clean = sim.session;
  auto config = traverse::engine::config_for(clean);
  traverse::geo::resolve_earth_field(clean, config);
  const double worst =
      worst_shift(traverse::engine::reconstruct(clean, config, traverse::engine::Mode::realtime),
                  traverse::engine::reconstruct(biased, config, traverse::engine::Mode::realtime));
  std::printf("a minute of fixes 8 m off: the walk moved by %.2f m at most\n", worst);
  EXPECT_LT(worst, 2.0);
}

namespace {

// Issue 27's measure on one simulated walk: at the fixes' times, the trajectory's RMS error over
// the fixes' own; and the real-time reconstruction beside it.
struct GnssWalk {
  traverse::testing::GnssComparison post, live;
  traverse::engine::Reconstruction realtime;
};

GnssWalk gnss_walk(const char* scenario, double declination_error_deg = 0) {
  const auto sim = traverse::sim::simulate(scenario);
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  if (declination_error_deg != 0)
    config.calibration.declination_deg = config.declination_deg.value_or(0) + declination_error_deg;
  GnssWalk w;
  w.realtime = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  w.live = traverse::testing::compare_at_fixes(w.realtime, sim);
  w.post = traverse::testing::compare_at_fixes(
      traverse::engine::reconstruct(s, config, traverse::engine::Mode::post), sim);
  return w;
}

int innovation_rejections(const traverse::engine::Reconstruction& r) {
  int n = 0;
  for (const auto& f : r.fixes) n += f.reason == "innovation";
  return n;
}

}  // namespace

TEST(Gnss, PostProcessingFollowsALongRunOfGoodFixes) {
  // Issue 27's two outdoor walks: 776 m up and down a hill with a guard rail bending the compass
  // for minutes (before: 3.47 times the fixes' RMS), and a 625 m loop with GNSS on half of it
  // (0.90). Post-processed, the walk is to be well inside the fixes' own error.
  for (const char* scenario : {"hillside", "park-loop"}) {
    const GnssWalk w = gnss_walk(scenario);
    std::printf(
        "%s: %d fixes, RMS %.2f m; trajectory post %.2f m (%.2f), real time %.2f m (%.2f)\n",
        scenario, w.post.fixes, w.post.rms_fixes_m, w.post.rms_trajectory_m, w.post.ratio(),
        w.live.rms_trajectory_m, w.live.ratio());
    EXPECT_GE(w.post.fixes, 200) << scenario;
    EXPECT_LE(w.post.ratio(), 0.7) << scenario;
  }
}

TEST(Gnss, AHeadingDivergenceIsReanchoredOnTheFixesInRealTime) {
  // The hillside walk: along the guard rail the compass is 8° off for three minutes and dead
  // reckoning walks away from the fixes. Their run agrees with itself, so it is evidence against
  // DR: re-acquired and, once the divergence has outlasted the receiver's error correlation
  // time, DR moved onto them; they are accepted. (Before, 36 good fixes were rejected as
  // `innovation`, and real time was 4.1 times the fixes' RMS; at least half of them now are not.)
  const GnssWalk w = gnss_walk("hillside");
  const int rejected = innovation_rejections(w.realtime);
  std::printf(
      "compass bent for minutes: %d innovation rejections of %d fixes, %d re-anchors; real time "
      "%.2f, post %.2f of the fixes' RMS\n",
      rejected, w.realtime.summary.fixes, w.realtime.summary.reanchors, w.live.ratio(),
      w.post.ratio());
  EXPECT_GE(w.realtime.summary.reanchors, 1);
  EXPECT_LE(rejected, 36 / 2);
  EXPECT_GE(w.realtime.summary.fixes_accepted, 0.95 * w.realtime.summary.fixes);
  EXPECT_LT(w.live.ratio(), 4.1 / 1.5);
}
