#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "api/sensorlogger.hpp"
#include "api/zip_writer.hpp"
#include "tests/unit/api_sensorlogger_fixture.hpp"

using traverse::api::parse_sensorlogger_files;
using traverse::api::parse_sensorlogger_zip;
using traverse::api::ParsedSession;
using traverse::api::ParseError;
using traverse::api::SensorLoggerFile;
using traverse::api::ZipWriter;
using traverse::engine::Session;

namespace {

std::string error_of(const std::vector<SensorLoggerFile>& files) {
  try {
    parse_sensorlogger_files(files);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

bool has_note(const ParsedSession& p, std::string_view text) {
  return std::any_of(p.notes.begin(), p.notes.end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

const std::string kAcc =
    "time,seconds_elapsed,z,y,x\n"
    "1700000000000000000,0,9.8,0,0\n"
    "1700000000010000000,0.01,9.7,0.1,0\n";
const std::string kGravity =
    "time,seconds_elapsed,z,y,x\n"
    "1700000000000000000,0,-1,0,0\n"
    "1700000000010000000,0.01,-1,0,0\n";

void expect_close(const std::vector<double>& a, const std::vector<double>& b, double tol,
                  const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(b[i])) {
      EXPECT_TRUE(std::isnan(a[i])) << what << "[" << i << "]";
      continue;
    }
    ASSERT_NEAR(a[i], b[i], tol) << what << "[" << i << "]";
  }
}

}  // namespace

TEST(SensorLoggerCsv, HeaderOrderAndIntegerNanoseconds) {
  // Columns in any order; a time beyond double precision stays exact (read as an integer).
  const ParsedSession p = parse_sensorlogger_files(
      {{"Metadata.csv", "version,device name,platform\n3,Pixel 8,android\n"},
       {"TotalAcceleration.csv",
        "x,time,z,y\n1,1700000000000000001,3,2\n4,1700000000000000003,6,5\n"}});
  const Session& s = p.session;
  ASSERT_EQ(s.accelerometer.size(), 2u);
  EXPECT_EQ(s.accelerometer.t[1], 2e-9);  // (…003 − …001) ns
  EXPECT_EQ(s.accelerometer.x[1], 4);
  EXPECT_EQ(s.accelerometer.y[1], 5);
  EXPECT_EQ(s.accelerometer.z[1], 6);
  EXPECT_NEAR(*s.t0_unix, 1700000000.0, 1e-6);
  EXPECT_EQ(s.device.model, "Pixel 8");
  EXPECT_EQ(s.format, "sensorlogger-zip");
  EXPECT_TRUE(s.gyroscope_bias_removed);  // "Gyroscope" is the OS's calibrated stream
}

TEST(SensorLoggerCsv, AccelerometerPlusGravityIosNegated) {
  // iOS (not standardised): gravity flat on a table is −z; Android's convention is +z.
  const ParsedSession p = parse_sensorlogger_files(
      {{"r/Accelerometer.csv",
        "time,z,y,x\n1700000000000000000,0.5,0,0\n1700000000010000000,0.25,0,0\n"},
       {"r/Gravity.csv",
        "time,z,y,x\n1700000000000000000,-9.8,0,0\n1700000000010000000,-9.8,0,0\n"},
       {"r/Metadata.csv", "version,device name,recording time,platform\n2,iPhone,x,ios\n"}});
  ASSERT_EQ(p.session.accelerometer.size(), 2u);
  EXPECT_DOUBLE_EQ(p.session.accelerometer.z[0], 9.3);
  EXPECT_DOUBLE_EQ(p.session.accelerometer.z[1], 9.55);
  EXPECT_TRUE(has_note(p, "acceleration and gravity negated"));
  // Standardised: already Android's.
  const ParsedSession q =
      parse_sensorlogger_files({{"Accelerometer.csv", "time,z,y,x\n1700000000000000000,0.5,0,0\n"},
                                {"Gravity.csv", "time,z,y,x\n1700000000000000000,9.8,0,0\n"},
                                {"Metadata.csv", "platform,standardisation\nios,true\n"}});
  EXPECT_DOUBLE_EQ(q.session.accelerometer.z[0], 10.3);
}

TEST(SensorLoggerCsv, GravityInterpolatedAtAccelerometerTimes) {
  const ParsedSession p = parse_sensorlogger_files(
      {{"Accelerometer.csv", "time,x,y,z\n1000000000,0,0,0\n1500000000,0,0,0\n"},
       {"Gravity.csv", "time,x,y,z\n1000000000,0,0,9\n2000000000,0,0,10\n"}});
  EXPECT_DOUBLE_EQ(p.session.accelerometer.z[1], 9.5);
  EXPECT_TRUE(has_note(p, "platform unknown"));
}

TEST(SensorLoggerCsv, SortsAndDropsRepeatedTimes) {
  const ParsedSession p = parse_sensorlogger_files(
      {{"TotalAcceleration.csv",
        "time,x,y,z\n3000,3,0,0\n1000,1,0,0\n2000,2,0,0\n2000,9,0,0\n\n"}});
  EXPECT_EQ(p.session.accelerometer.x, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(p.session.accelerometer.t, (std::vector<double>{0, 1e-6, 2e-6}));
  EXPECT_TRUE(has_note(p, "TotalAcceleration.csv: sorted by time (1 records were out of order)"));
  EXPECT_TRUE(has_note(p, "TotalAcceleration.csv: dropped 1 records repeating"));
}

TEST(SensorLoggerCsv, UnusedFilesAreNamed) {
  const ParsedSession p =
      parse_sensorlogger_files({{"w/TotalAcceleration.csv", "time,x,y,z\n1000,1,0,0\n"},
                                {"w/Orientation.csv", "time,qx\n1,2\n3,4\n"},
                                {"w/Microphone.mp4", "…"},
                                {"w/MagnetometerUncalibrated.csv", "time,x,y,z\n1000,1,2,3\n"}});
  EXPECT_EQ(p.session.magnetometer.size(), 1u);  // uncalibrated used when it is the only one
  EXPECT_TRUE(has_note(p, "not used: w/Microphone.mp4, w/Orientation.csv (2 rows)"))
      << p.notes.back();
}

TEST(SensorLoggerCsv, LocationInvalidAccuracies) {
  const ParsedSession p = parse_sensorlogger_files(
      {{"TotalAcceleration.csv", "time,x,y,z\n1000,1,0,0\n"},
       {"Location.csv",
        "time,latitude,longitude,altitude,horizontalAccuracy,verticalAccuracy,speed,bearing\n"
        "1000,47.1,8.5,400,-1,3,-1,-1\n2000,47.1,8.5,400,5,,1.2,90\n3000,0,0,0,5,3,0,0\n"}});
  const auto& g = p.session.gnss;
  ASSERT_EQ(g.size(), 2u);  // the 0°, 0° placeholder is dropped
  EXPECT_TRUE(std::isnan(g.h_acc_m[0]));
  EXPECT_EQ(g.h_acc_m[1], 5);
  EXPECT_TRUE(std::isnan(g.v_acc_m[1]));  // empty field
  EXPECT_TRUE(std::isnan(g.speed_mps[0]));
  EXPECT_EQ(g.course_deg[1], 90);
  EXPECT_TRUE(has_note(p, "1 fixes with a negative horizontalAccuracy (invalid)"));
  EXPECT_TRUE(has_note(p, "dropped 1 fixes at exactly 0°, 0°"));
}

TEST(SensorLoggerCsv, ErrorsNameFileLineAndColumn) {
  EXPECT_EQ(error_of({{"rec/Accelerometer.csv",
                       "time,seconds_elapsed,z,y,x\n1700000000000000000,0,1,2,3\n"
                       "1700000000010000000,0.01,1,abc,3\n"},
                      {"rec/Gravity.csv", kGravity}}),
            "line 3 (rec/Accelerometer.csv): column 4 (y): expected a number, found \"abc\"");
  EXPECT_EQ(error_of({{"TotalAcceleration.csv", "time,x,y,z\n1.5e18,1,2,3\n"}}),
            "line 2 (TotalAcceleration.csv): column 1 (time): expected an integer time in "
            "nanoseconds since 1970, found \"1.5e18\"");
  // A time before 1970 is refused (it overflowed the difference to the first time).
  EXPECT_EQ(error_of({{"TotalAcceleration.csv",
                       "time,x,y,z\n1700000000000000000,1,2,3\n-9223372036854775808,1,2,3\n"}}),
            "line 3 (TotalAcceleration.csv): column 1 (time): expected an integer time in "
            "nanoseconds since 1970, found \"-9223372036854775808\"");
  EXPECT_EQ(error_of({{"TotalAcceleration.csv", "time,x,y\n1,1,2\n"}}),
            "line 1 (TotalAcceleration.csv): header: expected a column named z, found columns "
            "time, x, y");
  EXPECT_EQ(error_of({{"TotalAcceleration.csv", "time,x,y,z\n1,1,2\n"}}),
            "line 2 (TotalAcceleration.csv): expected 4 comma-separated fields as in the header, "
            "found 3");
  EXPECT_EQ(
      error_of({{"TotalAcceleration.csv", "time,x,y,z\n1,1,2,\n"}}),
      "line 2 (TotalAcceleration.csv): column 4 (z): expected a number, found an empty field");
  EXPECT_EQ(
      error_of({{"TotalAcceleration.csv", "time,x,y,z\n1,1,2,3\n"},
                {"Location.csv", "time,latitude,longitude\n1,91,8\n"}}),
      "line 2 (Location.csv): column 2 (latitude): expected a latitude in degrees between -90 "
      "and 90, found \"91\"");
  // An altitude no walk has would reach the magnetic model's height domain (and floors).
  EXPECT_EQ(
      error_of({{"TotalAcceleration.csv", "time,x,y,z\n1,1,2,3\n"},
                {"Location.csv", "time,latitude,longitude,altitude\n1,47,8,400\n2,47,8,1e9\n"}}),
      "line 3 (Location.csv): column 4 (altitude): expected an altitude in metres between "
      "-12000 and 10000, found \"1e9\"");
}

TEST(SensorLoggerCsv, MissingAccelerometerIsAnError) {
  EXPECT_EQ(
      error_of({{"Gyroscope.csv", "time,x,y,z\n1,1,2,3\n"}, {"Orientation.csv", "time\n1\n"}}),
      "no accelerometer: expected Accelerometer with Gravity, or TotalAcceleration, with at "
      "least one record; found Gyroscope.csv, Orientation.csv");
  EXPECT_EQ(error_of({{"Accelerometer.csv", kAcc}}),
            "Accelerometer.csv is acceleration without gravity: expected Gravity or "
            "TotalAcceleration beside it, found neither");
  EXPECT_EQ(error_of({{"a/TotalAcceleration.csv", kAcc}, {"b/Gyroscope.csv", kAcc}}),
            "the export holds sensor files in more than one folder (\"a/\", \"b/\"): expected one "
            "recording, at the root or inside one folder");
}

TEST(SensorLoggerCsv, TruncatedZipIsAParseError) {
  const std::string zip =
      traverse::api::write_sensorlogger_zip(traverse::testing::synthetic_walk(2), false);
  for (std::size_t n : {std::size_t{0}, std::size_t{10}, zip.size() / 2, zip.size() - 1}) {
    try {
      parse_sensorlogger_zip(std::string_view(zip).substr(0, n));
      ADD_FAILURE() << "cut at " << n;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("zip archive"), std::string::npos) << e.what();
    }
  }
}

// Simulated walk → Sensor Logger zip → parse: every stream comes back.
class SensorLoggerRoundTrip : public ::testing::TestWithParam<bool> {};

TEST_P(SensorLoggerRoundTrip, ZipGivesTheSessionBack) {
  const Session sim = traverse::testing::synthetic_walk();
  const bool total = GetParam();
  const ParsedSession p = parse_sensorlogger_zip(traverse::api::write_sensorlogger_zip(sim, total));
  const Session& s = p.session;
  // The reader's t0 is the earliest sample: the accelerometer's t = 0.
  EXPECT_NEAR(*s.t0_unix, *sim.t0_unix, 1e-6);
  expect_close(s.accelerometer.t, sim.accelerometer.t, 1e-6, "acc.t");
  expect_close(s.accelerometer.x, sim.accelerometer.x, 1e-9, "acc.x");
  expect_close(s.accelerometer.y, sim.accelerometer.y, 1e-9, "acc.y");
  expect_close(s.accelerometer.z, sim.accelerometer.z, 1e-9, "acc.z");
  expect_close(s.gyroscope.t, sim.gyroscope.t, 1e-6, "gyro.t");
  expect_close(s.gyroscope.z, sim.gyroscope.z, 1e-6, "gyro.z");
  expect_close(s.magnetometer.x, sim.magnetometer.x, 1e-6, "mag.x");
  expect_close(s.barometer.pressure_hpa, sim.barometer.pressure_hpa, 1e-6, "baro");
  expect_close(s.gnss.t, sim.gnss.t, 1e-6, "gnss.t");
  expect_close(s.gnss.lat, sim.gnss.lat, 1e-9, "gnss.lat");
  expect_close(s.gnss.lon, sim.gnss.lon, 1e-9, "gnss.lon");
  expect_close(s.gnss.alt, sim.gnss.alt, 1e-9, "gnss.alt");
  expect_close(s.gnss.h_acc_m, sim.gnss.h_acc_m, 1e-9, "gnss.h_acc");  // NaN → -1 → NaN
  expect_close(s.gnss.course_deg, sim.gnss.course_deg, 1e-9, "gnss.course");
  EXPECT_TRUE(has_note(p, "2 fixes with a negative horizontalAccuracy (invalid)"));
  EXPECT_EQ(s.device.model, "Pixel, 8");
  EXPECT_EQ(s.device.id, "phone-7");
  EXPECT_EQ(has_note(p, "accelerometer = recording/Accelerometer.csv + recording/Gravity.csv"),
            !total);
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutTotalAcceleration, SensorLoggerRoundTrip, ::testing::Bool());
