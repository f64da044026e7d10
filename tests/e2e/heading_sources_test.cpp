// The compass and the gyroscope covering for each other on simulated walks with known truth
// (seed §4): the gyroscope bridges a compass outage of two minutes; without a gyroscope the last
// good azimuth is held through disturbances; without any known point the walk stays local.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "sim/simulator.hpp"
#include "tests/ipin_recordings.hpp"
#include "tests/sim_truth.hpp"

namespace {

using traverse::testing::mean_azimuth_error;

using traverse::engine::AzimuthSource;

void drop_between(traverse::engine::Vec3Series& s, double t0, double t1) {
  traverse::engine::Vec3Series kept;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.t[i] >= t0 && s.t[i] <= t1) continue;
    kept.t.push_back(s.t[i]);
    kept.x.push_back(s.x[i]);
    kept.y.push_back(s.y[i]);
    kept.z.push_back(s.z[i]);
  }
  s = std::move(kept);
}

}  // namespace

TEST(HeadingSources, GyroscopeBridgesATwoMinuteCompassOutage) {
  const auto sim = traverse::sim::simulate("intermittent-gnss");
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto intact = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  const double baseline = mean_azimuth_error(intact, sim.truth, 300, 420);
  EXPECT_FALSE(intact.summary.shared_compass_error);  // the simulated field is the Earth's
  drop_between(s.magnetometer, 300, 420);  // the compass is out for two minutes while walking
  for (const auto mode : {traverse::engine::Mode::realtime, traverse::engine::Mode::post}) {
    const auto r = traverse::engine::reconstruct(s, config, mode);
    int n = 0, gyro = 0;
    for (const auto& st : r.steps)
      if (st.t > 302 && st.t < 420) {
        ++n;
        gyro += st.azimuth_source == AzimuthSource::gyro;
      }
    ASSERT_GT(n, 150);
    EXPECT_EQ(gyro, n);  // nothing else was there to give the azimuth
    // Within a degree and a half of what the walk gets with its compass (the device swings a few
    // degrees about the walking direction at every step, for both).
    const double bridged = mean_azimuth_error(r, sim.truth, 300, 420);
    EXPECT_LT(bridged, baseline + 1.5) << "with the compass: " << baseline;
    std::printf("compass out 300-420 s: mean |azimuth error| %.2f deg (%.2f with it)\n", bridged,
                baseline);
    // The uncertainty grows while bridging and is reported.
    double sigma_before = 0, sigma_end = 0;
    for (const auto& st : r.steps) {
      if (st.t < 300) sigma_before = st.sigma_azimuth_deg;
      if (st.t < 420) sigma_end = st.sigma_azimuth_deg;
    }
    if (mode == traverse::engine::Mode::realtime) {
      EXPECT_GT(sigma_end, sigma_before);
    }
  }
}

TEST(HeadingSources, WithoutAGyroscopeTheLastGoodAzimuthIsHeld) {
  const auto sim = traverse::sim::simulate("disturbed-street");
  traverse::engine::Session s = sim.session;
  s.gyroscope = {};
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto r = traverse::engine::reconstruct(s, config);
  int held = 0, compass = 0, other = 0;
  for (const auto& st : r.steps) {
    if (st.azimuth_source == AzimuthSource::held) {
      ++held;
      EXPECT_TRUE(st.disturbed);
    } else if (st.azimuth_source == AzimuthSource::compass) {
      ++compass;
    } else {
      ++other;
    }
  }
  EXPECT_GT(held, 2);
  EXPECT_GT(compass, held);
  EXPECT_EQ(other, 0);
  EXPECT_EQ(r.summary.gyro_bias_source, "none");
  EXPECT_LT(mean_azimuth_error(r, sim.truth, 0, 1e9), 6.0);
}

// A session dated where the World Magnetic Model has no answer (a phone whose clock was reset
// to 1970) gets no declination, and a note saying why, rather than a field extrapolated 45 years.
TEST(HeadingSources, ADateOutsideTheModelsYearsGetsNoDeclination) {
  const auto sim = traverse::sim::simulate("loop");
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  EXPECT_EQ(traverse::geo::resolve_earth_field(s, config), "");
  EXPECT_TRUE(config.declination_deg.has_value());
  s.t0_unix = 0;
  config = traverse::engine::config_for(s);
  EXPECT_EQ(traverse::geo::resolve_earth_field(s, config),
            "the walk is dated in 1970, outside the years the World Magnetic Model answers for "
            "(2005 to 2040): magnetic declination not applied (azimuths are magnetic)");
  EXPECT_FALSE(config.declination_deg.has_value());
  EXPECT_FALSE(config.field_strength_ut.has_value());
  const auto r = traverse::engine::reconstruct(s, config);
  EXPECT_EQ(r.summary.declination_source, "none");
}

TEST(HeadingSources, WithoutKnownPointsTheWalkIsLocal) {
  const auto sim = traverse::sim::simulate("loop");
  traverse::engine::Session s = sim.session;
  s.control_points.clear();
  s.gnss = {};
  auto config = traverse::engine::config_for(s);
  const std::string note = traverse::geo::resolve_earth_field(s, config);
  EXPECT_NE(note.find("declination not applied"), std::string::npos);
  const auto r = traverse::engine::reconstruct(s, config);
  EXPECT_EQ(r.summary.anchor.kind, traverse::engine::Anchor::Kind::none);
  const auto placed = traverse::geo::place(r.steps, r.summary.anchor, "");
  EXPECT_FALSE(placed.georeferenced);
  EXPECT_EQ(placed.crs, "local");
  ASSERT_FALSE(placed.steps.empty());
  // Metres from the start: the loop closes near where it began.
  EXPECT_LT(std::hypot(placed.steps.back().x, placed.steps.back().y), 10.0);
}

// Seed Figure 4's two curves: where the field is clean the compass's own azimuth and the
// gyroscope's agree with the walk's, so both can be drawn beside it.
TEST(HeadingSources, TheCompassAndGyroAzimuthsOfAStepFollowTheWalk) {
  const auto sim = traverse::sim::simulate("loop");
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  auto gap = [](double a, double b) { return std::abs(std::remainder(a - b, 360.0)); };
  int n = 0;
  double compass = 0, gyro = 0;
  for (const auto& st : r.steps) {
    if (st.disturbed || !std::isfinite(st.compass_azimuth_deg)) continue;
    ++n;
    compass += gap(st.compass_azimuth_deg, st.azimuth_deg);
    gyro += gap(st.gyro_azimuth_deg, st.azimuth_deg);
  }
  ASSERT_GT(n, 100);
  EXPECT_LT(compass / n, 5.0);  // the step's compass azimuth, not its offset from the gyro
  EXPECT_LT(gyro / n, 25.0);    // integrated alone from its first alignment: it drifts
}

// A phone's calibrated field can start far off while the platform's own calibration settles
// (IPIN 2023 trial 23 rep03 reads 960 µT in its first seconds, trial 01 rep03 is 60 µT off):
// those first cells disagree with every later one, so the collector starts again, and every
// recording gets the 3-D calibration its gesture allows, near Android's own (offset ≈ 0).
TEST(HeadingSources, EveryIpinRecordingIsCalibratedOnceItsSensorSettles) {
  const auto paths = traverse::testing::ipin_recording_paths();
  if (paths.empty())
    GTEST_SKIP() << "no ipin2023-t3 recordings under ../shared/data or $TRAVERSE_DATA";
  int files = 0, restarts = 0;
  for (const auto& path : paths) {
    auto [name, s] = traverse::testing::read_ipin_recording(path);
    ++files;
    s.control_points.resize(1);
    auto config = traverse::engine::config_for(s);
    traverse::geo::resolve_earth_field(s, config);
    const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
    const auto& m = r.summary;
    EXPECT_TRUE(m.mag_calibration == "sphere" || m.mag_calibration == "ellipsoid")
        << name << ": " << m.mag_calibration;
    if (m.iron) {
      EXPECT_LT(std::hypot(m.iron->offset[0], m.iron->offset[1], m.iron->offset[2]), 8.0) << name;
    }
    restarts += m.mag_calibration_restarts > 0;
    // The museum's field is 22–40 µT against the Earth's 49: bent, so the shared error is modelled.
    EXPECT_TRUE(m.shared_compass_error) << name << ": field " << (m.iron ? m.iron->field_ut : 0);
  }
  ASSERT_GT(files, 0);
  EXPECT_GE(restarts, 1);
}
