// Steps on real walks (IPIN 2023 Track 3): the phone held in front of the body, a calibration
// gesture first, a turn at every landmark. Between two landmarks the walker walks, so the steps
// follow each other without a gap, and their lengths add up to about the landmark polyline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "engine/heading_smoother.hpp"
#include "geo/georeference.hpp"
#include "geo/local_tangent_plane.hpp"
#include "tests/ipin_recordings.hpp"

namespace {

// One recording reconstructed in real time by the protocol: the first landmark only.
struct IpinRun {
  std::string name;
  traverse::engine::Session session;  // as read: every landmark
  std::vector<traverse::engine::ControlPoint> landmarks;
  traverse::engine::Reconstruction r;
  std::vector<traverse::engine::HeadingRecord> records;
};

IpinRun realtime_from_first_landmark(const std::filesystem::path& path) {
  IpinRun run;
  auto recording = traverse::testing::read_ipin_recording(path);
  run.name = recording.name;
  run.session = std::move(recording.session);
  run.landmarks = run.session.control_points;
  traverse::engine::Session s = run.session;
  if (!s.control_points.empty()) s.control_points.resize(1);
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  run.r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime, &run.records);
  return run;
}

TEST(IpinSteps, NoStepIsMissedBetweenLandmarks) {
  const auto paths = traverse::testing::ipin_recording_paths();
  if (paths.empty())
    GTEST_SKIP() << "no ipin2023-t3 recordings under ../shared/data or $TRAVERSE_DATA";
  int files = 0;
  for (const auto& path : paths) {
    // Trial 52 climbs stairs between its landmarks: its polyline is not the walked path.
    if (path.filename().string().find("Trial52") != std::string::npos) continue;
    const auto [name, session, landmarks, r, records] = realtime_from_first_landmark(path);
    ++files;
    ASSERT_GE(landmarks.size(), 3u) << name;
    const traverse::geo::LocalTangentPlane ltp(landmarks[0].lat, landmarks[0].lon, 0);
    double walked = 0, polyline = 0;
    for (std::size_t k = 0; k + 1 < landmarks.size(); ++k) {
      const auto a = ltp.to_local(landmarks[k].lat, landmarks[k].lon, 0);
      const auto b = ltp.to_local(landmarks[k + 1].lat, landmarks[k + 1].lon, 0);
      const double leg = std::hypot(b.e_m - a.e_m, b.n_m - a.n_m);
      polyline += leg;
      double previous = NAN;
      for (const auto& step : r.steps) {
        if (step.t <= landmarks[k].t || step.t > landmarks[k + 1].t) continue;
        walked += step.length_m;
        // A leg of a few metres is walked: no pause of more than the slowest step inside it
        // (before the detector kept a turn's weak steps, 2 s gaps were common there).
        if (leg >= 3.0 && std::isfinite(previous)) {
          EXPECT_LT(step.t - previous, 1.6) << name << ": no step before " << step.t << " s";
        }
        previous = step.t;
      }
    }
    // Trial 21 rep01's walker takes longer steps than the seeded model says (0.85 of the path).
    EXPECT_NEAR(walked / polyline, 1.0, 0.2) << name;
  }
  ASSERT_GT(files, 0);
}

// The first 20–40 s of every file are a calibration gesture (the phone waved about in every
// orientation), then the walker stands until the walk starts at the first landmark. The
// gesture's swings are not steps: they move nothing and are reported apart.
TEST(IpinSteps, TheCalibrationGestureIsNotWalking) {
  const auto paths = traverse::testing::ipin_recording_paths();
  if (paths.empty())
    GTEST_SKIP() << "no ipin2023-t3 recordings under ../shared/data or $TRAVERSE_DATA";
  for (const auto& path : paths) {
    const auto [name, session, landmarks, r, records] = realtime_from_first_landmark(path);
    ASSERT_FALSE(landmarks.empty()) << name;
    const double walk_starts = landmarks.front().t;
    int before = 0, during = 0;
    for (const auto& step : r.steps) {
      before += step.t < walk_starts;
      during += step.t >= walk_starts;
    }
    // Before these were told apart, 31–60 swings a file were counted as steps.
    EXPECT_LE(before, 10) << name;
    EXPECT_GE(r.summary.steps_while_handled, 20) << name;
    EXPECT_GT(during, 60) << name;  // the walks themselves: 81–300 steps
  }
}

// The phones' gyroscope streams are the OS's calibrated ones: the heading filter treats what is
// left of the bias as a residual, and the compass's errors do not teach it a bias of degrees a
// second.
TEST(IpinHeading, ThePhonesCalibratedGyroscopeKeepsASmallResidualBias) {
  const auto paths = traverse::testing::ipin_recording_paths();
  if (paths.empty())
    GTEST_SKIP() << "no ipin2023-t3 recordings under ../shared/data or $TRAVERSE_DATA";
  for (const auto& path : paths) {
    const auto [name, session, landmarks, r, records] = realtime_from_first_landmark(path);
    EXPECT_TRUE(session.gyroscope_bias_removed) << name;
    // (A walker who stood still enough for a still period has the bias measured instead.)
    EXPECT_TRUE(r.summary.gyro_bias_source == "removed by the OS" ||
                r.summary.gyro_bias_source == "still period")
        << name << ": " << r.summary.gyro_bias_source;
    double largest = 0;
    for (const auto& rec : records)
      if (rec.valid) largest = std::max(largest, std::abs(rec.b) * 180 / std::numbers::pi);
    std::printf("%s: largest residual bias %.2f deg/s\n", name.c_str(), largest);
    EXPECT_LT(largest, 1.0) << name;  // 0.07–0.82 here; with the raw prior 0.4–1.8
  }
}

}  // namespace
