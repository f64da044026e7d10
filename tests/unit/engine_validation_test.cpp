#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "engine/validation.hpp"

namespace traverse::engine {
namespace {

// A clean session: 100 samples of each IMU stream at 50 Hz, a device lying flat.
Vec3Series flat(double x, double y, double z) {
  Vec3Series s;
  for (int i = 0; i < 100; ++i) {
    s.t.push_back(i * 0.02);
    s.x.push_back(x);
    s.y.push_back(y);
    s.z.push_back(z);
  }
  return s;
}

Session clean_session() {
  Session s;
  s.accelerometer = flat(0, 0, 9.81);
  s.gyroscope = flat(0.001, -0.002, 0.0005);
  s.magnetometer = flat(0, 20, -40);
  return s;
}

const ValidationIssue* find(const ValidationReport& r, const std::string& stream,
                            const std::string& kind) {
  for (const auto& i : r.issues)
    if (i.stream == stream && i.kind == kind) return &i;
  return nullptr;
}

int count_kind(const ValidationReport& r, const std::string& kind) {
  int n = 0;
  for (const auto& i : r.issues) n += i.kind == kind;
  return n;
}

TEST(Validation, CleanSessionHasNoIssues) {
  const ValidationReport r = validate(clean_session());
  EXPECT_TRUE(r.issues.empty());
  EXPECT_TRUE(r.usable());
  EXPECT_EQ(r.warnings(), 0u);
  EXPECT_EQ(r.first_error(), "");
}

TEST(Validation, NaNValueIsAWarningNamingStreamIndexAndField) {
  Session s = clean_session();
  s.gyroscope.y[3] = std::numeric_limits<double>::quiet_NaN();
  const ValidationReport r = validate(s);
  const ValidationIssue* i = find(r, "gyroscope", "non_finite");
  ASSERT_NE(i, nullptr);
  EXPECT_EQ(i->severity, Severity::warning);
  EXPECT_EQ(i->index, 3u);
  EXPECT_EQ(i->field, "y");
  EXPECT_EQ(i->count, 1u);
  EXPECT_NE(i->message.find("gyroscope[3].y"), std::string::npos) << i->message;
  EXPECT_NE(i->message.find("dropped"), std::string::npos) << i->message;
  EXPECT_TRUE(r.usable());  // 1 % dropped
  EXPECT_EQ(r.warnings(), 1u);
}

TEST(Validation, InfinityIsNonFiniteToo) {
  Session s = clean_session();
  s.magnetometer.z[50] = -std::numeric_limits<double>::infinity();
  const ValidationReport r = validate(s);
  const ValidationIssue* i = find(r, "magnetometer", "non_finite");
  ASSERT_NE(i, nullptr);
  EXPECT_NE(i->message.find("magnetometer[50].z"), std::string::npos) << i->message;
}

TEST(Validation, TimeBackwardsIsAnError) {
  Session s = clean_session();
  s.accelerometer.t[12] = s.accelerometer.t[11] - 0.01;
  const ValidationReport r = validate(s);
  const ValidationIssue* i = find(r, "accelerometer", "time_backwards");
  ASSERT_NE(i, nullptr);
  EXPECT_EQ(i->severity, Severity::error);
  EXPECT_EQ(i->index, 12u);
  EXPECT_EQ(i->field, "t");
  EXPECT_DOUBLE_EQ(i->value, 0.21);
  EXPECT_FALSE(r.usable());
  EXPECT_NE(r.first_error().find("accelerometer[12].t"), std::string::npos) << r.first_error();
}

TEST(Validation, DuplicateTimeIsAWarning) {
  Session s = clean_session();
  s.magnetometer.t[5] = s.magnetometer.t[4];
  const ValidationReport r = validate(s);
  const ValidationIssue* i = find(r, "magnetometer", "duplicate");
  ASSERT_NE(i, nullptr);
  EXPECT_EQ(i->severity, Severity::warning);
  EXPECT_EQ(i->index, 5u);
  EXPECT_TRUE(r.usable());
  EXPECT_EQ(find(r, "magnetometer", "time_backwards"), nullptr);
}

TEST(Validation, GapLongerThanHalfASecondIsAWarning) {
  Session s = clean_session();
  for (std::size_t k = 40; k < s.accelerometer.size(); ++k) s.accelerometer.t[k] += 0.6;
  const ValidationReport r = validate(s);
  const ValidationIssue* i = find(r, "accelerometer", "gap");
  ASSERT_NE(i, nullptr);
  EXPECT_EQ(i->severity, Severity::warning);
  EXPECT_EQ(i->index, 40u);
  EXPECT_NE(i->message.find("accelerometer[40]"), std::string::npos) << i->message;
  EXPECT_NE(i->message.find("0.62"), std::string::npos) << i->message;  // the gap's length
  EXPECT_TRUE(r.usable());                                              // a gap is kept

  // 0.4 s is within the limit.
  Session t = clean_session();
  for (std::size_t k = 40; k < t.accelerometer.size(); ++k) t.accelerometer.t[k] += 0.38;
  EXPECT_EQ(find(validate(t), "accelerometer", "gap"), nullptr);
}

TEST(Validation, ImpossibleAccelerometerValue) {
  Session s = clean_session();
  s.accelerometer.x[7] = 500;
  const ValidationReport r = validate(s);
  const ValidationIssue* i = find(r, "accelerometer", "impossible");
  ASSERT_NE(i, nullptr);
  EXPECT_EQ(i->severity, Severity::warning);
  EXPECT_EQ(i->index, 7u);
  EXPECT_EQ(i->field, "x");
  EXPECT_DOUBLE_EQ(i->value, 500);
  EXPECT_NE(i->message.find("accelerometer[7].x = 500"), std::string::npos) << i->message;
  EXPECT_NE(i->message.find("160"), std::string::npos) << i->message;  // the limit expected

  // 150 m/s² (15 g) is within a phone's range.
  Session t = clean_session();
  t.accelerometer.x[7] = 150;
  EXPECT_EQ(find(validate(t), "accelerometer", "impossible"), nullptr);
}

TEST(Validation, ImpossibleBarometerAndGnss) {
  Session s = clean_session();
  for (int i = 0; i < 10; ++i) {
    s.barometer.t.push_back(i);
    s.barometer.pressure_hpa.push_back(i == 4 ? 2000 : 950);
  }
  s.gnss.t = {1, 2};
  s.gnss.lat = {46.5, 95.0};
  s.gnss.lon = {6.6, 6.6};
  const ValidationReport r = validate(s);
  const ValidationIssue* b = find(r, "barometer", "impossible");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->index, 4u);
  EXPECT_EQ(b->field, "pressure_hpa");
  const ValidationIssue* g = find(r, "gnss", "impossible");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->index, 1u);
}

TEST(Validation, MoreThanTenPercentUnusableIsAnError) {
  Session s = clean_session();
  for (int k = 0; k < 15; ++k) s.gyroscope.x[2 + 5 * k] = std::nan("");
  const ValidationReport r = validate(s);
  const ValidationIssue* m = find(r, "gyroscope", "mostly_unusable");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->severity, Severity::error);
  EXPECT_NE(m->message.find("15 of 100"), std::string::npos) << m->message;
  EXPECT_FALSE(r.usable());
}

TEST(Validation, TenPercentUnusableIsStillUsable) {
  Session s = clean_session();
  for (int k = 0; k < 10; ++k) s.gyroscope.x[2 + 5 * k] = std::nan("");
  const ValidationReport r = validate(s);
  EXPECT_EQ(find(r, "gyroscope", "mostly_unusable"), nullptr);
  EXPECT_TRUE(r.usable());
}

TEST(Validation, MissingAccelerometerIsAnError) {
  Session s = clean_session();
  s.accelerometer = {};
  const ValidationReport r = validate(s);
  const ValidationIssue* i = find(r, "accelerometer", "missing");
  ASSERT_NE(i, nullptr);
  EXPECT_EQ(i->severity, Severity::error);
  EXPECT_FALSE(r.usable());
  EXPECT_EQ(r.first_error(),
            "accelerometer: expected at least 2 samples, found 0 (the steps are found in the "
            "accelerometer stream)");
}

// A time whose date cannot be written (t0 + t beyond the year 9999) is refused here, with the
// sample, and not by the output's clock after the whole walk was reconstructed.
TEST(Validation, TimesBeyondTheWritableDatesAreAnError) {
  Session s = clean_session();
  for (double& t : s.gyroscope.t) t += 3e11;
  EXPECT_EQ(find(validate(s), "gyroscope", "date_out_of_range"), nullptr);  // no t0: relative
  s.t0_unix = 1780304400.0;                                                 // 2026-06-01
  const ValidationReport r = validate(s);
  const ValidationIssue* i = find(r, "gyroscope", "date_out_of_range");
  ASSERT_NE(i, nullptr);
  EXPECT_EQ(i->index, 0u);
  EXPECT_FALSE(r.usable());
  EXPECT_EQ(find(r, "accelerometer", "date_out_of_range"), nullptr);
  EXPECT_NE(describe(*i).find("t0 + t is after the year 9999"), std::string::npos) << describe(*i);
}

// An altitude no walk has (the WMM's height domain is passed to it, and floors counted from it)
// is refused with its sample; an unknown one (NaN) is not.
TEST(Validation, ImpossibleAltitudesAreAnError) {
  Session s = clean_session();
  s.gnss.t = {1, 2, 3};
  s.gnss.lat = {46.5, 46.5, 46.5};
  s.gnss.lon = {6.6, 6.6, 6.6};
  s.gnss.alt = {400, traverse::engine::kNaN, 400};
  s.control_points.push_back({});
  s.control_points[0].t = 1, s.control_points[0].lat = 46.5, s.control_points[0].lon = 6.6;
  EXPECT_TRUE(validate(s).usable());
  s.gnss.alt[2] = 1e9;
  s.control_points[0].alt = -1e300;
  const ValidationReport r = validate(s);
  EXPECT_FALSE(r.usable());
  const ValidationIssue* g = find(r, "gnss", "impossible_altitude");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->index, 2u);
  EXPECT_EQ(describe(*g),
            "gnss[2].alt = 1e+09: expected a height in metres between -12000 and 10000");
  EXPECT_NE(find(r, "control_points", "impossible_altitude"), nullptr);
}

TEST(Validation, IssuesOfOneKindAreCountedNotRepeated) {
  Session s = clean_session();
  for (int k : {3, 9, 20, 33, 71}) s.gyroscope.z[k] = std::nan("");
  const ValidationReport r = validate(s);
  EXPECT_EQ(count_kind(r, "non_finite"), 1);
  const ValidationIssue* i = find(r, "gyroscope", "non_finite");
  ASSERT_NE(i, nullptr);
  EXPECT_EQ(i->count, 5u);
  EXPECT_EQ(i->index, 3u);  // the first one is kept in full
  EXPECT_NE(describe(*i).find("gyroscope[3].z"), std::string::npos);
  EXPECT_NE(describe(*i).find("and 4 more like it"), std::string::npos) << describe(*i);
}

TEST(Validation, EachStreamCountsItsOwnIssues) {
  Session s = clean_session();
  s.gyroscope.z[3] = std::nan("");
  s.magnetometer.x[8] = std::nan("");
  const ValidationReport r = validate(s);
  EXPECT_EQ(count_kind(r, "non_finite"), 2);
  EXPECT_EQ(find(r, "magnetometer", "non_finite")->index, 8u);
}

TEST(Validation, NonFiniteControlPointIsAnError) {
  Session s = clean_session();
  ControlPoint cp;
  cp.t = 1.0;
  cp.lat = 46.5;  // lon left NaN
  s.control_points.push_back(cp);
  const ValidationReport r = validate(s);
  const ValidationIssue* i = find(r, "control_points", "non_finite");
  ASSERT_NE(i, nullptr);
  EXPECT_FALSE(r.usable());
}

const char* const kXyz[] = {"x", "y", "z"};

TEST(StreamValidator, CountsSeenAcceptedAndDropped) {
  StreamValidator v("gyroscope", limits_for("gyroscope"));
  const double ok[3] = {0.1, 0.2, 0.3};
  const double fast[3] = {0.1, 40.0, 0.3};  // 40 rad/s > 35 rad/s
  EXPECT_TRUE(v.check(0.00, ok, kXyz, 3));
  EXPECT_FALSE(v.check(0.01, fast, kXyz, 3));
  EXPECT_TRUE(v.check(0.02, ok, kXyz, 3));
  EXPECT_FALSE(v.check(0.02, ok, kXyz, 3));   // duplicate
  EXPECT_FALSE(v.check(0.015, ok, kXyz, 3));  // backwards
  EXPECT_TRUE(v.check(0.03, ok, kXyz, 3));
  EXPECT_EQ(v.seen(), 6u);
  EXPECT_EQ(v.accepted(), 3u);
  EXPECT_EQ(v.dropped(), 3u);
  ASSERT_EQ(v.issues().size(), 3u);
  EXPECT_EQ(v.issues()[0].kind, "impossible");
  EXPECT_EQ(v.issues()[0].index, 1u);
  EXPECT_EQ(v.issues()[0].field, "y");
  EXPECT_EQ(v.issues()[1].kind, "duplicate");
  EXPECT_EQ(v.issues()[1].index, 3u);
  EXPECT_EQ(v.issues()[2].kind, "time_backwards");
  EXPECT_EQ(v.issues()[2].severity, Severity::error);
  EXPECT_NE(v.issues()[2].message.find("gyroscope[4].t"), std::string::npos)
      << v.issues()[2].message;
}

TEST(StreamValidator, DroppedSampleDoesNotAdvanceTheClock) {
  // A sample dropped for its value does not count as the previous time: 0.5 s after the last
  // accepted one is a gap even though a dropped sample came in between.
  StreamValidator v("accelerometer", limits_for("accelerometer"));
  const double ok[3] = {0, 0, 9.81};
  const double bad[3] = {0, std::nan(""), 9.81};
  EXPECT_TRUE(v.check(0.0, ok, kXyz, 3));
  EXPECT_FALSE(v.check(0.3, bad, kXyz, 3));
  EXPECT_TRUE(v.check(0.6, ok, kXyz, 3));
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[1].kind, "gap");
}

TEST(StreamValidator, NonFiniteTimeIsAnError) {
  StreamValidator v("magnetometer", limits_for("magnetometer"));
  const double ok[3] = {0, 20, -40};
  EXPECT_FALSE(v.check(std::nan(""), ok, kXyz, 3));
  ASSERT_EQ(v.issues().size(), 1u);
  EXPECT_EQ(v.issues()[0].kind, "non_finite_time");
  EXPECT_EQ(v.issues()[0].severity, Severity::error);
  EXPECT_NE(v.issues()[0].message.find("magnetometer[0].t"), std::string::npos);
}

TEST(StreamValidator, RangeOfAScalarStream) {
  StreamValidator v("barometer", limits_for("barometer"));
  const char* const f[] = {"pressure_hpa"};
  const double low = 200, ok = 1013.25, high = 1200;
  EXPECT_FALSE(v.check(0, &low, f, 1));
  EXPECT_TRUE(v.check(1, &ok, f, 1));
  EXPECT_FALSE(v.check(2, &high, f, 1));
  ASSERT_EQ(v.issues().size(), 1u);
  EXPECT_EQ(v.issues()[0].count, 2u);
  EXPECT_NE(v.issues()[0].message.find("250"), std::string::npos) << v.issues()[0].message;
}

TEST(StreamValidator, NoLimitsAcceptsAnyFiniteValue) {
  StreamValidator v("other", limits_for("other"));
  const double big[1] = {1e9};
  const char* const f[] = {"v"};
  EXPECT_TRUE(v.check(0, big, f, 1));
  EXPECT_TRUE(v.check(1000, big, f, 1));  // no gap limit either
  EXPECT_TRUE(v.issues().empty());
}

}  // namespace
}  // namespace traverse::engine
