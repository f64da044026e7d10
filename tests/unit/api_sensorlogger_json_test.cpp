#include <gtest/gtest.h>

#include <cmath>

#include "api/sensorlogger.hpp"
#include "tests/unit/api_parse_error_of.hpp"
#include "tests/unit/api_sensorlogger_fixture.hpp"

using traverse::api::parse_sensorlogger_json;
using traverse::api::ParseError;

namespace {

std::string error_of(std::string_view json) {
  return traverse::test::parse_error_of([&] { parse_sensorlogger_json(json); });
}

}  // namespace

TEST(SensorLoggerJson, ReadsTheDocumentedExample) {
  const auto p = parse_sensorlogger_json(R"([
  {"sensor": "Accelerometer", "time": "1698501144401773000", "seconds_elapsed": "0.21677294921875",
   "z": "-0.10382747650146484", "y": "-0.0009566396474838257", "x": "0.06110857427120209"},
  {"sensor": "Gravity", "time": "1698501144401773000", "z": "9.8", "y": "0", "x": "0"},
  {"sensor": "Orientation", "time": "1698501144401773000", "qx": "0"},
  {"sensor": "Location", "time": "1698501145514000000", "seconds_elapsed": "1.328999755859375",
   "bearingAccuracy": "0", "speedAccuracy": "0", "verticalAccuracy": "1.773818016052246",
   "horizontalAccuracy": "-1", "speed": "0", "bearing": "0", "altitude": "214.1999969482422",
   "longitude": "8.5", "latitude": 47.25}
])");
  const auto& s = p.session;
  EXPECT_EQ(s.format, "sensorlogger-json");
  EXPECT_TRUE(s.gyroscope_bias_removed);
  ASSERT_EQ(s.accelerometer.size(), 1u);
  EXPECT_DOUBLE_EQ(s.accelerometer.z[0], 9.8 - 0.10382747650146484);
  ASSERT_EQ(s.gnss.size(), 1u);
  EXPECT_EQ(s.gnss.lat[0], 47.25);  // numbers are accepted beside strings
  EXPECT_TRUE(std::isnan(s.gnss.h_acc_m[0]));
  EXPECT_NEAR(s.gnss.t[0], 1.112227, 1e-9);
  EXPECT_NE(p.notes.back().find("not used: Orientation (1 records)"), std::string::npos);
}

TEST(SensorLoggerJson, RoundTripOfASimulatedWalk) {
  const traverse::engine::Session sim = traverse::testing::synthetic_walk(3);
  const auto p = parse_sensorlogger_json(traverse::api::write_sensorlogger_json(sim));
  const auto& s = p.session;
  ASSERT_EQ(s.accelerometer.size(), sim.accelerometer.size());
  ASSERT_EQ(s.gyroscope.size(), sim.gyroscope.size());
  ASSERT_EQ(s.magnetometer.size(), sim.magnetometer.size());
  ASSERT_EQ(s.barometer.size(), sim.barometer.size());
  ASSERT_EQ(s.gnss.size(), sim.gnss.size());
  for (std::size_t i = 0; i < s.accelerometer.size(); ++i) {
    ASSERT_NEAR(s.accelerometer.t[i], sim.accelerometer.t[i], 1e-6);
    ASSERT_EQ(s.accelerometer.z[i], sim.accelerometer.z[i]);
  }
  EXPECT_NEAR(s.magnetometer.t[7], sim.magnetometer.t[7], 1e-6);
  EXPECT_TRUE(std::isnan(s.gnss.h_acc_m[2]));
  EXPECT_EQ(s.gnss.h_acc_m[1], 4.5);
  EXPECT_EQ(s.device.id, "phone-7");
  EXPECT_NEAR(*s.t0_unix, *sim.t0_unix, 1e-6);
}

TEST(SensorLoggerJson, ErrorsNameLineRecordAndField) {
  EXPECT_EQ(
      error_of("[{\"sensor\":\"Gyroscope\",\"time\":\"1\",\"x\":\"1\",\"y\":\"2\",\"z\":\"3\"},\n"
               "{\"sensor\":\"Gyroscope\",\"time\":\"2\",\"x\":\"1\",\"y\":\"zz\",\"z\":\"3\"}]"),
      "line 2, [1].y (Gyroscope): expected a number, found \"zz\"");
  EXPECT_EQ(error_of("[{\"sensor\":\"Gyroscope\",\"time\":\"1\",\"x\":\"1\",\"y\":\"2\"}]"),
            "line 1, [0].z (Gyroscope): expected a member \"z\", found none");
  EXPECT_EQ(error_of("[{\"time\":\"1\"}]"),
            "line 1, [0]: expected a member \"sensor\" naming the sensor, found none");
  EXPECT_EQ(error_of("[{\"sensor\":\"Gyroscope\",\"time\":\"1.5\",\"x\":1,\"y\":2,\"z\":3}]"),
            "line 1, [0].time (Gyroscope): expected an integer time in nanoseconds since 1970, "
            "found \"1.5\"");
  EXPECT_EQ(error_of("[{\"sensor\":\"Gyroscope\",\"time\":\"-1\",\"x\":1,\"y\":2,\"z\":3}]"),
            "line 1, [0].time (Gyroscope): expected an integer time in nanoseconds since 1970, "
            "found \"-1\"");
  EXPECT_NE(error_of("[{\"sensor\":\"Gyroscope\",\"time\":\"1\"").find("malformed JSON"),
            std::string::npos);
  EXPECT_EQ(error_of("[{\"sensor\":\"Gyroscope\",\"time\":\"1\",\"x\":1,\"y\":2,\"z\":3}]"),
            "no accelerometer: expected Accelerometer with Gravity, or TotalAcceleration, with at "
            "least one record; found Gyroscope records");
  EXPECT_EQ(error_of("{}"), "line 1: expected a JSON array of Sensor Logger records, found \"{}\"");
  // A zip given as JSON: simdjson's first pass refuses it without a position; we find one.
  EXPECT_EQ(error_of("[{\"sensor\":\"Gyroscope\",\n\"time\":\"1\x03\"}]"),
            "line 2: malformed JSON: a control character (a byte below 0x20) that is not escaped "
            "(is this a binary file?)");
  EXPECT_EQ(error_of("[{\"sensor\":\"Gyroscope\",\n\n\"time\":\"\xff\"}]"),
            "line 3: malformed JSON: invalid UTF-8");
}

TEST(SensorLoggerJson, EveryTruncationIsAParseError) {
  const std::string json =
      traverse::api::write_sensorlogger_json(traverse::testing::synthetic_walk(0.05));
  for (std::size_t n = 0; n + 1 < json.size(); n += 3) {
    try {
      parse_sensorlogger_json(std::string_view(json).substr(0, n));
      ADD_FAILURE() << "cut at " << n << " parsed";
    } catch (const ParseError&) {
    }
  }
}
