#include <gtest/gtest.h>

#include "tests/unit/test_normal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "engine/engine.hpp"

namespace traverse::engine {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGait_hz = 1.8;

using traverse::testing::Normal;

void push(Vec3Series& s, double t, Vec3 v) {
  s.t.push_back(t);
  s.x.push_back(v.x);
  s.y.push_back(v.y);
  s.z.push_back(v.z);
}

// A device lying flat (up = +z device), +y forward, heading magnetic north: the field
// (0, 20, −40) µT is 20 µT horizontal along +y and 40 µT downwards. The walker stands still for
// `still_s`, walks for `walk_s` at 1.8 steps/s (vertical specific force 9.81 + 2.5·sin(2π·1.8·t),
// with a forward surge so that the walking direction is the +y axis), then stands still for
// `still_s` again. Accelerometer and gyroscope at 100 Hz, magnetometer at 50 Hz, each on its own
// slightly offset clock.
Session walk_north(double still_s, double walk_s) {
  Session s;
  s.format = "test";
  Normal noise{42};
  const Vec3 gyro_bias{0.002, -0.001, 0.003};
  const double end = 2 * still_s + walk_s;
  auto walking = [&](double t) { return t >= still_s && t < still_s + walk_s; };
  for (int i = 0; i * 0.01 < end; ++i) {
    const double t = i * 0.01;
    // The body surges forwards (+y) at every step and sways sideways (x) at every stride.
    const double ph = 2 * kPi * kGait_hz * (t - still_s);
    const bool w = walking(t);
    const double gait = w ? 2.5 * std::sin(ph) : 0.0;
    const double surge = w ? 1.5 * std::cos(ph) : 0.0, sway = w ? 0.4 * std::sin(ph / 2) : 0.0;
    push(s.accelerometer, t,
         {sway + 0.03 * noise(), surge + 0.03 * noise(), 9.81 + gait + 0.03 * noise()});
    push(s.gyroscope, t + 0.004,
         gyro_bias + Vec3{0.002 * noise(), 0.002 * noise(), 0.002 * noise()});
  }
  for (int i = 0; i * 0.02 < end; ++i)
    push(s.magnetometer, i * 0.02 + 0.007,
         {0.2 * noise(), 20 + 0.2 * noise(), -40 + 0.2 * noise()});
  return s;
}

double azimuth_error_deg(double azimuth_deg, double expected_deg) {
  return std::abs(std::remainder(azimuth_deg - expected_deg, 360.0));
}

TEST(EngineCore, WalkingNorthGivesStepsAtTheGaitRateHeadingNorth) {
  const Session s = walk_north(3.0, 20.0);
  const Reconstruction r = reconstruct(s, config_for(s));
  ASSERT_GT(r.steps.size(), 20u);
  // 20 s at 1.8 Hz: 36 steps, give or take the first ones needed to confirm the walk.
  EXPECT_NEAR(static_cast<double>(r.steps.size()), 36.0, 2.0);
  EXPECT_EQ(r.summary.steps, static_cast<int>(r.steps.size()));
  EXPECT_NEAR(r.summary.steps / r.summary.duration_s, kGait_hz, 0.1);
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const Step& st = r.steps[i];
    EXPECT_EQ(st.index, static_cast<int>(i));
    EXPECT_GT(st.t, 3.0);
    EXPECT_LT(st.t, 23.5);
    EXPECT_NEAR(st.frequency_hz, kGait_hz, 0.15) << "step " << i;
    EXPECT_LT(azimuth_error_deg(st.azimuth_deg, 0.0), 3.0)
        << "step " << i << " at " << st.azimuth_deg;
    EXPECT_GE(st.azimuth_deg, 0.0);
    EXPECT_LT(st.azimuth_deg, 360.0);
    EXPECT_FALSE(st.disturbed) << "step " << i;
    EXPECT_GT(st.length_m, 0.3);
    if (i > 0) {
      EXPECT_GT(st.t, r.steps[i - 1].t);
      EXPECT_GT(st.n_m, r.steps[i - 1].n_m) << "step " << i;  // moving north
      EXPECT_GE(st.var_n + st.var_e, r.steps[i - 1].var_n + r.steps[i - 1].var_e);
    }
  }
  const Step& last = r.steps.back();
  EXPECT_GT(last.n_m, 0.9 * r.summary.distance_m);
  EXPECT_LT(std::abs(last.e_m), 0.06 * r.summary.distance_m);
  double walked = 0;
  for (const auto& st : r.steps) walked += st.length_m;
  EXPECT_NEAR(r.summary.distance_m, walked, 1e-9);
  EXPECT_EQ(r.summary.disturbed_steps, 0);
  EXPECT_EQ(r.summary.declination_source, "none");
  EXPECT_EQ(r.summary.samples[traverse::engine::Sensor::accelerometer], s.accelerometer.size());
  EXPECT_EQ(r.summary.samples[traverse::engine::Sensor::gyroscope], s.gyroscope.size());
  EXPECT_EQ(r.summary.samples[traverse::engine::Sensor::magnetometer], s.magnetometer.size());
  EXPECT_TRUE(r.summary.issues.empty());
}

TEST(EngineCore, DeclinationTurnsTheAzimuth) {
  const Session s = walk_north(3.0, 10.0);
  EngineConfig c = config_for(s);
  c.declination_deg = 10.0;  // magnetic north is 10° east of true north
  const Reconstruction r = reconstruct(s, c);
  ASSERT_GT(r.steps.size(), 10u);
  EXPECT_EQ(r.summary.declination_source, "wmm");
  for (const auto& st : r.steps) EXPECT_LT(azimuth_error_deg(st.azimuth_deg, 10.0), 3.0);
  EXPECT_GT(r.steps.back().e_m, 0.1 * r.steps.back().n_m);
}

// Feeds a session stream by stream in chunks of `chunk_s`: the accelerometer's chunk first,
// then the gyroscope's, then the magnetometer's.
std::vector<Step> push_in_chunks(const Session& s, const EngineConfig& c, double chunk_s,
                                 bool prime, EngineSummary* summary = nullptr,
                                 const std::function<void(Engine&, double)>& before_chunk = {}) {
  Engine e(c);
  std::vector<Step> out;
  std::size_t ia = 0, ig = 0, im = 0;
  const auto& a = s.accelerometer;
  const auto& g = s.gyroscope;
  const auto& m = s.magnetometer;
  if (prime) {
    // Each stream's first sample in time order, so the core knows all three streams exist.
    e.push_accelerometer(a.t[0], a.x[0], a.y[0], a.z[0]);
    e.push_gyroscope(g.t[0], g.x[0], g.y[0], g.z[0]);
    e.push_magnetometer(m.t[0], m.x[0], m.y[0], m.z[0]);
    ia = ig = im = 1;
  }
  for (double t_end = chunk_s; ia < a.size() || ig < g.size() || im < m.size(); t_end += chunk_s) {
    if (before_chunk) before_chunk(e, t_end - chunk_s);
    for (; ia < a.size() && a.t[ia] < t_end; ++ia)
      e.push_accelerometer(a.t[ia], a.x[ia], a.y[ia], a.z[ia]);
    for (; ig < g.size() && g.t[ig] < t_end; ++ig)
      e.push_gyroscope(g.t[ig], g.x[ig], g.y[ig], g.z[ig]);
    for (; im < m.size() && m.t[im] < t_end; ++im)
      e.push_magnetometer(m.t[im], m.x[im], m.y[im], m.z[im]);
    auto st = e.take_steps();
    out.insert(out.end(), st.begin(), st.end());
  }
  e.finish();
  auto st = e.take_steps();
  out.insert(out.end(), st.begin(), st.end());
  if (summary) *summary = e.summary();
  return out;
}

void expect_same_steps(const std::vector<Step>& got, const std::vector<Step>& expected) {
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].index, expected[i].index);
    EXPECT_EQ(got[i].t, expected[i].t) << "step " << i;
    EXPECT_EQ(got[i].azimuth_deg, expected[i].azimuth_deg) << "step " << i;
    EXPECT_EQ(got[i].e_m, expected[i].e_m) << "step " << i;
    EXPECT_EQ(got[i].n_m, expected[i].n_m) << "step " << i;
    EXPECT_EQ(got[i].var_e, expected[i].var_e) << "step " << i;
    EXPECT_EQ(got[i].azimuth_source, expected[i].azimuth_source) << "step " << i;
  }
}

TEST(EngineCore, ChunkedPushGivesTheSameStepsAsReconstruct) {
  // The live core against reconstruct()'s real-time pass (the post pass smooths the headings).
  const Session s = walk_north(3.0, 12.0);
  const EngineConfig c = config_for(s);
  const Reconstruction r = reconstruct(s, c, Mode::realtime);
  ASSERT_GT(r.steps.size(), 15u);
  expect_same_steps(push_in_chunks(s, c, 0.3, true), r.steps);
}

TEST(EngineCore, ChunkedPushFromTheVeryFirstSample) {
  // No priming: the accelerometer's first chunk arrives before any gyroscope or magnetometer
  // sample, so the core cannot yet know that those streams exist.
  const Session s = walk_north(3.0, 12.0);
  const EngineConfig c = config_for(s);
  const Reconstruction r = reconstruct(s, c, Mode::realtime);
  EngineSummary sum;
  const std::vector<Step> chunked = push_in_chunks(s, c, 0.3, false, &sum);
  std::size_t late = 0;
  for (const auto& i : sum.issues)
    if (i.kind == "late") late = i.count;
  EXPECT_EQ(late, 0u);
  expect_same_steps(chunked, r.steps);
}

// Feeds a session sample by sample in time order, as a live device sends it, every step taken
// as soon as it is decided. At equal times the streams go in `tie_order` (a device may send the
// magnetometer's sample of an instant before the accelerometer's).
enum Feed { kAcc, kGyr, kMag, kBaro, kFix };
std::vector<Step> push_one_by_one(const Session& s, const EngineConfig& c,
                                  const std::array<Feed, 5>& tie_order,
                                  std::vector<ScreenedFix>* fixes = nullptr) {
  Engine e(c);
  std::vector<Step> out;
  std::size_t next[5] = {0, 0, 0, 0, 0};
  const std::vector<double>* times[5] = {&s.accelerometer.t, &s.gyroscope.t, &s.magnetometer.t,
                                         &s.barometer.t, &s.gnss.t};
  while (true) {
    int pick = -1;
    double t_pick = 0;
    for (const Feed f : tie_order) {
      if (next[f] >= times[f]->size()) continue;
      const double t = (*times[f])[next[f]];
      if (pick < 0 || t < t_pick) {
        pick = f;
        t_pick = t;
      }
    }
    if (pick < 0) break;
    const std::size_t i = next[pick]++;
    switch (pick) {
      case kAcc:
        e.push_accelerometer(t_pick, s.accelerometer.x[i], s.accelerometer.y[i],
                             s.accelerometer.z[i]);
        break;
      case kGyr:
        e.push_gyroscope(t_pick, s.gyroscope.x[i], s.gyroscope.y[i], s.gyroscope.z[i]);
        break;
      case kMag:
        e.push_magnetometer(t_pick, s.magnetometer.x[i], s.magnetometer.y[i], s.magnetometer.z[i]);
        break;
      case kBaro:
        e.push_pressure(t_pick, s.barometer.pressure_hpa[i]);
        break;
      default:
        e.push_gnss({t_pick, s.gnss.lat[i], s.gnss.lon[i], s.gnss.alt[i], s.gnss.h_acc_m[i]});
    }
    for (auto& st : e.take_steps()) out.push_back(st);
  }
  e.finish();
  for (auto& st : e.take_steps()) out.push_back(st);
  if (fixes) *fixes = e.take_fixes();
  return out;
}

// walk_north with every stream on the accelerometer's clock: the gyroscope at its instants, the
// magnetometer at every other one.
Session walk_north_one_clock(double still_s, double walk_s) {
  Session s = walk_north(still_s, walk_s);
  s.gyroscope.t = s.accelerometer.t;
  for (std::size_t i = 0; i < s.magnetometer.size(); ++i) s.magnetometer.t[i] = 0.02 * i;
  return s;
}

constexpr std::array<Feed, 5> kReconstructOrder{kAcc, kGyr, kMag, kBaro, kFix};
constexpr std::array<Feed, 5> kReversedOrder{kFix, kBaro, kMag, kGyr, kAcc};

TEST(EngineCore, SamplesOfOneInstantGiveTheSameStepsInWhateverOrderTheyCome) {
  // Found by tests/fuzz/fuzz_engine: the first sample (a magnetometer's) made the core take the
  // other streams as having been pushed at its time, so their samples of that very instant came
  // after it; and a stream counted as present from its push, before its samples were used.
  const Session s = walk_north_one_clock(3.0, 12.0);
  const Reconstruction r = reconstruct(s, config_for(s), Mode::realtime);
  ASSERT_GT(r.steps.size(), 15u);
  expect_same_steps(push_one_by_one(s, config_for(s), kReversedOrder), r.steps);
  expect_same_steps(push_one_by_one(s, config_for(s), kReconstructOrder), r.steps);
}

TEST(EngineCore, AStreamThatResumesAfterAStallKeepsTheOrderOfItsFirstInstant) {
  // The accelerometer starts 2 s after the gyroscope (stalled by then); its first sample shares
  // its instant with a gyroscope sample already pushed, and must still be used before it.
  Session s = walk_north_one_clock(3.0, 12.0);
  auto& a = s.accelerometer;
  const std::size_t skip = 200;  // 2 s at 100 Hz
  for (auto* v : {&a.t, &a.x, &a.y, &a.z}) v->erase(v->begin(), v->begin() + skip);
  const Reconstruction r = reconstruct(s, config_for(s), Mode::realtime);
  ASSERT_GT(r.steps.size(), 15u);
  expect_same_steps(push_one_by_one(s, config_for(s), kReversedOrder), r.steps);
}

TEST(EngineCore, AFixMeetsTheTraverseAsItStoodAtTheFixsTime) {
  // A fix (and a barometer sample) pushed while earlier IMU samples still wait for a slower
  // stream was used at once, ahead of them: the live position update then met an older traverse
  // than reconstruct()'s did. Both now wait for the IMU streams to reach their time.
  Session s = walk_north(3.0, 12.0);
  // The magnetometer at 5 Hz: the IMU samples of each 0.2 s wait for its next sample.
  Vec3Series slow;
  for (std::size_t i = 0; i < s.magnetometer.size(); i += 10)
    push(slow, s.magnetometer.t[i],
         {s.magnetometer.x[i], s.magnetometer.y[i], s.magnetometer.z[i]});
  s.magnetometer = slow;
  EngineConfig c = config_for(s);
  ControlPoint start;
  start.t = 0.5;
  start.lat = 46.5191;
  start.lon = 6.5668;
  start.alt = 400;
  c.control_points = {start};
  for (int i = 0; i < 60; ++i) {
    const double t = 3.15 + 0.2 * i;  // 143 ms after a magnetometer sample, 57 ms before the next
    s.gnss.t.push_back(t);
    // Northwards at about 1.3 m/s, 2 m east of the walk.
    s.gnss.lat.push_back(start.lat + 1.3 * 0.2 * i / 111195.0);
    s.gnss.lon.push_back(start.lon + 2.0 / (111195.0 * std::cos(start.lat * kPi / 180)));
    s.gnss.alt.push_back(400);
    s.gnss.h_acc_m.push_back(4.0);
    s.gnss.v_acc_m.push_back(kNaN);
    s.gnss.speed_mps.push_back(kNaN);
    s.gnss.course_deg.push_back(kNaN);
  }
  for (int i = 0; i * 0.04 < 18.0; ++i) {
    s.barometer.t.push_back(0.013 + 0.04 * i);
    s.barometer.pressure_hpa.push_back(963.0 - 0.0004 * i);
  }
  const Reconstruction r = reconstruct(s, c, Mode::realtime);
  int moved = 0;
  for (const auto& f : r.fixes) moved += f.moved_position;
  ASSERT_GT(moved, 3);  // the fixes do move the traverse, so their timing matters
  std::vector<ScreenedFix> fixes;
  expect_same_steps(push_one_by_one(s, c, kReconstructOrder, &fixes), r.steps);
  ASSERT_EQ(fixes.size(), r.fixes.size());
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    EXPECT_EQ(fixes[i].reason, r.fixes[i].reason) << "fix " << i;
    EXPECT_EQ(fixes[i].moved_position, r.fixes[i].moved_position) << "fix " << i;
    if (!std::isnan(r.fixes[i].innovation_m)) {  // NaN: no dead reckoning yet to compare with
      EXPECT_EQ(fixes[i].innovation_m, r.fixes[i].innovation_m) << "fix " << i;
    }
  }
}

TEST(EngineCore, ThePlaceLearntBeforeTheFirstSampleIsAsIfConfigured) {
  // A live session learns its place from its first fix: given before any sample, the Earth's
  // field and the grid act exactly as in the configuration.
  const Session s = walk_north(3.0, 12.0);
  EngineConfig known = config_for(s);
  known.declination_deg = 10.0;
  known.field_strength_ut = 44.7;
  known.field_dip_deg = 63.4;
  known.grid_azimuth_deg = 8.0;
  const Reconstruction r = reconstruct(s, known, Mode::realtime);
  EngineSummary sum;
  const auto live = push_in_chunks(s, config_for(s), 0.3, false, &sum, [](Engine& e, double t) {
    if (t == 0) {
      e.set_earth_field(10.0, 44.7, 63.4);
      e.set_grid(8.0, 3);
    }
  });
  expect_same_steps(live, r.steps);
  EXPECT_EQ(sum.declination_source, "wmm");
  EXPECT_NEAR(sum.declination_deg, 10.0, 1e-12);
  EXPECT_NEAR(sum.grid_azimuth_deg, 8.0, 1e-12);
  EXPECT_EQ(sum.grid_learnt_sessions, 3);
  EXPECT_GT(sum.grid_aligned_steps, 5);
}

TEST(EngineCore, ADeclinationLearntMidWalkTurnsTheStepsAfterIt) {
  const Session s = walk_north(3.0, 30.0);
  EngineSummary sum;
  const auto live = push_in_chunks(s, config_for(s), 0.3, true, &sum, [](Engine& e, double t) {
    if (std::abs(t - 12.0) < 0.1) e.set_earth_field(10.0, 44.7, 63.4);
  });
  ASSERT_GT(live.size(), 40u);
  EXPECT_EQ(sum.declination_source, "wmm");
  for (const auto& st : live) {
    if (st.t < 12.0) {
      EXPECT_LT(azimuth_error_deg(st.azimuth_deg, 0.0), 3.0) << st.t;
    } else if (st.t > 25.0) {
      EXPECT_LT(azimuth_error_deg(st.azimuth_deg, 10.0), 3.0) << st.t;
    }
  }
}

TEST(EngineCore, PostProcessingKeepsTheStepsAndOnlyMovesTheSummits) {
  const Session s = walk_north(3.0, 12.0);
  const Reconstruction live = reconstruct(s, config_for(s), Mode::realtime);
  const Reconstruction post = reconstruct(s, config_for(s), Mode::post);
  ASSERT_EQ(live.steps.size(), post.steps.size());
  for (std::size_t i = 0; i < live.steps.size(); ++i) {
    EXPECT_EQ(post.steps[i].t, live.steps[i].t);
    EXPECT_EQ(post.steps[i].length_m, live.steps[i].length_m);
    EXPECT_LT(azimuth_error_deg(post.steps[i].azimuth_deg, 0.0), 3.0) << "step " << i;
  }
  EXPECT_NEAR(post.summary.distance_m, live.summary.distance_m, 1e-9);
}

TEST(EngineCore, StandingStillGivesNoSteps) {
  const Session s = walk_north(10.0, 0.0);
  const Reconstruction r = reconstruct(s, config_for(s));
  EXPECT_TRUE(r.steps.empty());
  EXPECT_EQ(r.summary.steps, 0);
  EXPECT_EQ(r.summary.distance_m, 0.0);
  EXPECT_EQ(r.summary.duration_s, 0.0);
  // 20 s still: the gyroscope bias comes from the still period.
  EXPECT_EQ(r.summary.gyro_bias_source, "still period");
  EXPECT_GE(r.summary.still_periods, 1);
  EXPECT_NEAR(r.summary.gyro_bias_rad_s.x, 0.002, 1e-3);
  EXPECT_NEAR(r.summary.gyro_bias_rad_s.y, -0.001, 1e-3);
  EXPECT_NEAR(r.summary.gyro_bias_rad_s.z, 0.003, 1e-3);
}

TEST(EngineCore, StoredGyroBiasIsReportedAsStored) {
  const Session s = walk_north(1.0, 8.0);  // too short a still period to estimate b̄
  EngineConfig c = config_for(s);
  c.calibration.gyro_bias_rad_s = std::array<double, 3>{0.002, -0.001, 0.003};
  const Reconstruction r = reconstruct(s, c);
  EXPECT_EQ(r.summary.gyro_bias_source, "stored");
  EXPECT_EQ(r.summary.gyro_bias_rad_s, (Vec3{0.002, -0.001, 0.003}));

  const Reconstruction none = reconstruct(s, config_for(s));
  EXPECT_EQ(none.summary.gyro_bias_source, "none");
}

TEST(EngineCore, ControlPointAnchorsTheTraverse) {
  const Session s = walk_north(3.0, 10.0);
  EngineConfig c = config_for(s);
  ControlPoint late;
  late.t = 9.0;
  late.lat = 46.6;
  late.lon = 6.6;
  late.name = "second";
  ControlPoint cp;
  cp.t = 6.0;
  cp.lat = 46.5191;
  cp.lon = 6.5668;
  cp.alt = 400;
  cp.sigma_m = 0.3;
  cp.name = "survey mark A";
  c.control_points = {late, cp};  // the earliest one is the start, whatever the order
  const Reconstruction r = reconstruct(s, c);
  const Anchor& a = r.summary.anchor;
  EXPECT_EQ(a.kind, Anchor::Kind::control_point);
  EXPECT_EQ(to_string(a.kind), "control_point");
  EXPECT_TRUE(a.resolved);
  EXPECT_EQ(a.name, "survey mark A");
  EXPECT_DOUBLE_EQ(a.t, 6.0);
  EXPECT_DOUBLE_EQ(a.lat, 46.5191);
  EXPECT_DOUBLE_EQ(a.lon, 6.5668);
  EXPECT_DOUBLE_EQ(a.sigma_m, 0.3);
  // Its traverse coordinates are those after the last step at or before t = 6 s.
  const Step* before = nullptr;
  for (const auto& st : r.steps)
    if (st.t <= 6.0) before = &st;
  ASSERT_NE(before, nullptr);
  EXPECT_EQ(a.n_m, before->n_m);
  EXPECT_EQ(a.e_m, before->e_m);
  EXPECT_EQ(a.var_n, before->var_n);
  EXPECT_GT(a.n_m, 0.0);

  const Reconstruction plain = reconstruct(s, config_for(s));
  EXPECT_EQ(plain.summary.anchor.kind, Anchor::Kind::none);
  EXPECT_FALSE(plain.summary.anchor.resolved);
}

TEST(EngineCore, NaNSampleIsDroppedAndReported) {
  const Session s = walk_north(3.0, 5.0);
  Engine e(config_for(s));
  const auto& a = s.accelerometer;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (i == 250)
      e.push_accelerometer(a.t[i], a.x[i], std::nan(""), a.z[i]);
    else
      e.push_accelerometer(a.t[i], a.x[i], a.y[i], a.z[i]);
  }
  e.finish();
  const EngineSummary sum = e.summary();
  EXPECT_EQ(sum.samples[traverse::engine::Sensor::accelerometer], a.size() - 1);
  const ValidationIssue* issue = nullptr;
  for (const auto& i : sum.issues)
    if (i.kind == "non_finite") issue = &i;
  ASSERT_NE(issue, nullptr);
  EXPECT_EQ(issue->stream, "accelerometer");
  EXPECT_EQ(issue->index, 250u);
  EXPECT_EQ(issue->field, "y");
  EXPECT_NE(issue->message.find("accelerometer[250].y"), std::string::npos) << issue->message;
  EXPECT_GT(sum.steps, 5);  // one dropped sample does not stop the walk
}

// Steps without a gyroscope or a compass still count and measure; the summary says what their
// azimuths are worth.
TEST(EngineCore, MissingHeadingSensorsAreSaid) {
  const auto kinds = [](const Session& s) {
    std::vector<std::string> out;
    const Reconstruction r = reconstruct(s, config_for(s));
    EXPECT_GT(r.summary.steps, 5);
    for (const auto& i : r.summary.issues) out.push_back(i.kind);
    return out;
  };
  const Session both = walk_north(3.0, 5.0);
  Session no_compass = both, neither = both;
  no_compass.magnetometer = {};
  neither.magnetometer = {};
  neither.gyroscope = {};
  const std::vector<std::string> none;
  EXPECT_EQ(kinds(both), none);
  EXPECT_EQ(kinds(no_compass), std::vector<std::string>{"no_north"});
  EXPECT_EQ(kinds(neither), std::vector<std::string>{"no_heading"});
  Session compass_only = both;
  compass_only.gyroscope = {};
  EXPECT_EQ(kinds(compass_only), none);
}

// With no compass and no GNSS the azimuths are turns from an assumed 0°, of unknown offset: the
// smoothed σ says so at π, as the real-time pass does, and never past it.
TEST(EngineCore, UnknownOffsetIsSaidAtPiInPost) {
  Session s = walk_north(3.0, 120.0);
  s.magnetometer = {};
  for (const Mode mode : {Mode::realtime, Mode::post}) {
    const Reconstruction r = reconstruct(s, config_for(s), mode);
    ASSERT_GT(r.summary.steps, 100);
    for (const Step& st : r.steps) ASSERT_LE(st.sigma_azimuth_deg, 180.0) << st.t;
    EXPECT_DOUBLE_EQ(r.steps.back().sigma_azimuth_deg, 180.0);
  }
}

TEST(EngineCore, TimeBackwardsSampleIsDroppedNotFatal) {
  Engine e(EngineConfig{});
  e.push_accelerometer(0.00, 0, 0, 9.81);
  e.push_accelerometer(0.01, 0, 0, 9.81);
  e.push_accelerometer(0.005, 0, 0, 9.81);
  e.push_accelerometer(0.02, 0, 0, 9.81);
  e.finish();
  const EngineSummary sum = e.summary();
  EXPECT_EQ(sum.samples[traverse::engine::Sensor::accelerometer], 3u);
  ASSERT_EQ(sum.issues.size(), 1u);
  EXPECT_EQ(sum.issues[0].kind, "time_backwards");
  EXPECT_EQ(sum.issues[0].index, 2u);
}

}  // namespace
}  // namespace traverse::engine
