#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>

#include "api/native_session.hpp"
#include "engine/step_length.hpp"
#include "tests/unit/api_parse_error_of.hpp"

using traverse::api::parse_native_session;
using traverse::api::ParsedSession;
using traverse::api::write_native_session;
using traverse::engine::Session;

namespace {

constexpr const char* kAccel =
    R"("accelerometer":{"t":[0,0.01,0.02],"x":[0.1,0.2,0.3],"y":[9.8,9.7,9.9],"z":[1,2,3]})";

std::string document(const std::string& members, const std::string& streams = kAccel) {
  return "{\"format\":\"traverse-session/1\",\n\"streams\":{" + streams + "}" +
         (members.empty() ? "" : ",\n" + members) + "}";
}

std::string error_of(const std::string& json) {
  return traverse::test::parse_error_of([&] { parse_native_session(json); });
}

}  // namespace

TEST(NativeSession, MinimalDocument) {
  const ParsedSession p = parse_native_session(document(""));
  const Session& s = p.session;
  EXPECT_EQ(s.format, "traverse-session/1");
  EXPECT_FALSE(s.gyroscope_bias_removed);  // a device's own stream: its raw bias
  ASSERT_EQ(s.accelerometer.size(), 3u);
  EXPECT_EQ(s.accelerometer.t[1], 0.01);
  EXPECT_EQ(s.accelerometer.x[2], 0.3);
  EXPECT_EQ(s.accelerometer.y[0], 9.8);
  EXPECT_EQ(s.accelerometer.z[2], 3.0);
  EXPECT_TRUE(s.gyroscope.empty());
  EXPECT_FALSE(s.t0_unix.has_value());
  EXPECT_EQ(to_string(s.device.placement), "unknown");
  EXPECT_TRUE(p.notes.empty());
}

TEST(NativeSession, AllMembers) {
  const std::string json = R"({
  "format": "traverse-session/1", "id": "8f0b6c1e",
  "t0": "2026-11-20T11:30:00.25+02:00",
  "device": {"id": "pns-17", "model": "PNS \"belt\"", "placement": "belt", "forward_axis": "-z"},
  "subject": {"id": "walker-a", "height_m": 1.78, "leg_length_m": 0.92},
  "streams": {
    "accelerometer": {"t": [0], "x": [1], "y": [2], "z": [3]},
    "gyroscope": {"x": [0.5, 0.25], "t": [0, 0.01], "y": [-1e-3, 0], "z": [2, 3]},
    "magnetometer": {"t": [], "x": [], "y": [], "z": []},
    "barometer": {"t": [0, 1], "pressure_hpa": [976.2, 976.25]},
    "gnss": {"t": [1, 2], "lat": [49.46, 49.47], "lon": [11.11, 11.12], "alt": [346, null],
             "h_acc_m": [9, 10], "speed_mps": [null, 1.5]}
  },
  "control_points": [
    {"t": 61.42, "lat": 49.4613164, "lon": 11.1109644, "alt": 346.0, "sigma_m": 0.3, "floor": 0, "name": "L1"},
    {"t": 70, "lat": -33.5, "lon": -70.25}
  ],
  "calibration": {"mag_offset_ut": [1, 2, 3], "mag_soft_iron": [[1, 0, 0], [0, 2, 0], [0, 0, 3]],
                  "gyro_bias_rad_s": [0.01, -0.02, 0.03], "gyro_bias_removed": true,
                  "declination_deg": 3.5,
                  "misalignment_deg": -4}
})";
  const Session s = parse_native_session(json).session;
  EXPECT_EQ(s.id, "8f0b6c1e");
  ASSERT_TRUE(s.t0_unix.has_value());
  EXPECT_EQ(*s.t0_unix, 1795167000.25);
  EXPECT_EQ(s.device.id, "pns-17");
  EXPECT_EQ(s.device.model, "PNS \"belt\"");
  EXPECT_EQ(to_string(s.device.placement), "belt");
  EXPECT_EQ(s.device.forward_axis, "-z");
  EXPECT_EQ(s.subject.id, "walker-a");
  EXPECT_EQ(s.subject.height_m, 1.78);
  EXPECT_EQ(s.subject.leg_length_m, 0.92);
  ASSERT_EQ(s.gyroscope.size(), 2u);
  EXPECT_EQ(s.gyroscope.x[1], 0.25);
  EXPECT_EQ(s.gyroscope.y[0], -1e-3);
  EXPECT_TRUE(s.magnetometer.empty());
  EXPECT_EQ(s.barometer.pressure_hpa[1], 976.25);
  ASSERT_EQ(s.gnss.size(), 2u);
  EXPECT_EQ(s.gnss.lon[1], 11.12);
  EXPECT_EQ(s.gnss.alt[0], 346.0);
  EXPECT_TRUE(std::isnan(s.gnss.alt[1]));
  EXPECT_EQ(s.gnss.h_acc_m[1], 10.0);
  ASSERT_EQ(s.gnss.v_acc_m.size(), 2u);  // absent optional field: all NaN
  EXPECT_TRUE(std::isnan(s.gnss.v_acc_m[0]) && std::isnan(s.gnss.v_acc_m[1]));
  EXPECT_TRUE(std::isnan(s.gnss.speed_mps[0]));
  EXPECT_EQ(s.gnss.speed_mps[1], 1.5);
  EXPECT_TRUE(std::isnan(s.gnss.course_deg[1]));
  ASSERT_EQ(s.control_points.size(), 2u);
  EXPECT_EQ(s.control_points[0].name, "L1");
  EXPECT_EQ(s.control_points[0].sigma_m, 0.3);
  EXPECT_EQ(s.control_points[0].floor, 0);
  EXPECT_EQ(s.control_points[0].alt, 346.0);
  EXPECT_EQ(s.control_points[1].lat, -33.5);
  EXPECT_EQ(s.control_points[1].sigma_m, 0.5);
  EXPECT_FALSE(s.control_points[1].floor.has_value());
  EXPECT_TRUE(std::isnan(s.control_points[1].alt));
  const auto& c = s.calibration;
  ASSERT_TRUE(c.mag_offset_ut && c.mag_soft_iron && c.gyro_bias_rad_s);
  EXPECT_EQ((*c.mag_offset_ut)[2], 3.0);
  EXPECT_EQ((*c.mag_soft_iron)[4], 2.0);
  EXPECT_EQ((*c.mag_soft_iron)[8], 3.0);
  EXPECT_EQ((*c.mag_soft_iron)[1], 0.0);
  EXPECT_EQ((*c.gyro_bias_rad_s)[1], -0.02);
  EXPECT_EQ(c.declination_deg, 3.5);
  EXPECT_EQ(c.misalignment_deg, -4.0);
  EXPECT_TRUE(s.gyroscope_bias_removed);
}

TEST(NativeSession, FlatSoftIron) {
  const Session s =
      parse_native_session(document(R"("calibration":{"mag_soft_iron":[1,2,3,4,5,6,7,8,9]})"))
          .session;
  ASSERT_TRUE(s.calibration.mag_soft_iron);
  EXPECT_EQ((*s.calibration.mag_soft_iron)[5], 6.0);
}

TEST(NativeSession, UnknownMetadataMembersAreNoted) {
  const ParsedSession p =
      parse_native_session(document(R"("app":"x","device":{"os":"android","id":"d"})"));
  EXPECT_EQ(p.session.device.id, "d");
  ASSERT_EQ(p.notes.size(), 1u);
  EXPECT_EQ(p.notes[0], "ignored unknown members (not used by the engine): app device.os");
}

TEST(NativeSession, WrongTypeInSampleArray) {
  EXPECT_EQ(error_of("{\"format\":\"traverse-session/1\",\n\"streams\":{\"accelerometer\":\n"
                     "{\"t\":[0,1,2],\"x\":[1,\"a\",3],\"y\":[1,2,3],\"z\":[1,2,3]}}}"),
            "line 3, streams.accelerometer.x[1]: expected a number, found a string \"a\"");
  EXPECT_EQ(
      error_of(document("", R"("accelerometer":{"t":[0,true],"x":[1,2],"y":[1,2],"z":[1,2]})")),
      "line 2, streams.accelerometer.t[1]: expected a number, found true");
  EXPECT_EQ(
      error_of(document("", R"("accelerometer":{"t":[0,1],"x":[1,null],"y":[1,2],"z":[1,2]})")),
      "line 2, streams.accelerometer.x[1]: expected a number, found null");
  EXPECT_EQ(
      error_of(document("", R"("accelerometer":{"t":[0,1],"x":[1,2],"y":[1,[2]],"z":[1,2]})")),
      "line 2, streams.accelerometer.y[1]: expected a number, found an array");
  EXPECT_EQ(error_of(document("", R"("accelerometer":{"t":0,"x":[1],"y":[1],"z":[1]})")),
            "line 2, streams.accelerometer.t: expected an array of numbers, found the number 0");
  EXPECT_EQ(error_of(document("", R"("accelerometer":{"t":[1e999],"x":[1],"y":[1],"z":[1]})")),
            "line 2, streams.accelerometer.t[0]: expected a number, found a malformed or "
            "out-of-range number \"1e999\"");
  // A NUL or control byte in a number is shown escaped, not cut off or printed raw.
  EXPECT_EQ(error_of(document("", std::string(R"("accelerometer":{"t":[0,1.5)") + '\0' +
                                      R"(7],"x":[1,2],"y":[1,2],"z":[1,2]})")),
            "line 2, streams.accelerometer.t[1]: expected a number, found a malformed or "
            "out-of-range number \"1.5\\x007\"");
}

TEST(NativeSession, ColumnsOfUnequalLength) {
  EXPECT_EQ(error_of(document("", std::string(kAccel) +
                                      ",\n\"gyroscope\":{\"t\":[0,1,2],\"x\":[1,2],\"y\":[1,2,3],"
                                      "\"z\":[1,2,3]}")),
            "line 3, streams.gyroscope: t has 3 values, x has 2");
  EXPECT_EQ(error_of(document(
                "", R"("barometer":{"t":[0],"pressure_hpa":[1,2]},)" + std::string(kAccel))),
            "line 2, streams.barometer: t has 1 values, pressure_hpa has 2");
}

TEST(NativeSession, StreamNamesAndFields) {
  EXPECT_EQ(error_of(document("", std::string(kAccel) + ",\n\"thermometer\":{}")),
            "line 3, streams: unknown stream \"thermometer\" (known streams: accelerometer, "
            "gyroscope, magnetometer, barometer, gnss)");
  EXPECT_EQ(error_of(document("", R"("gyroscope":{"t":[],"x":[],"y":[],"z":[]})")),
            "line 2, streams: missing the required stream \"accelerometer\"");
  EXPECT_EQ(error_of(document("", R"("accelerometer":{"t":[],"x":[],"y":[],"w":[]})")),
            "line 2, streams.accelerometer: unknown field \"w\" (expected t, x, y, z)");
  EXPECT_EQ(error_of(document("", R"("accelerometer":{"t":[],"x":[],"y":[]})")),
            "line 2, streams.accelerometer: missing field \"z\" (expected t, x, y, z)");
  EXPECT_EQ(error_of(document("", R"("accelerometer":{"t":[],"x":[],"x":[],"y":[],"z":[]})")),
            "line 2, streams.accelerometer: duplicate member \"x\"");
  EXPECT_EQ(error_of(document("", R"("accelerometer":[])")),
            "line 2, streams.accelerometer: expected an object, found an array");
  EXPECT_EQ(
      error_of(document("", std::string(kAccel) + R"(,"gnss":{"t":[1],"lat":[91],"lon":[0]})")),
      "line 2, streams.gnss.lat[0]: expected a latitude in degrees between -90 and 90, "
      "found 91");
  EXPECT_EQ(
      error_of(document("", std::string(kAccel) + R"(,"gnss":{"t":[1],"lat":[null],"lon":[0]})")),
      "line 2, streams.gnss.lat[0]: expected a number, found null");
  EXPECT_EQ(error_of(document(
                "", std::string(kAccel) + R"(,"gnss":{"t":[1],"lat":[1],"lon":[0],"alt":["x"]})")),
            "line 2, streams.gnss.alt[0]: expected a number or null, found a string \"x\"");
  EXPECT_EQ(error_of("{\"format\":\"traverse-session/1\"}"),
            "line 1: missing member \"streams\" (with at least \"accelerometer\")");
}

TEST(NativeSession, FormatMember) {
  EXPECT_EQ(error_of("{\"format\":\"traverse-session/2\",\"streams\":{}}"),
            "line 1, format: expected \"traverse-session/1\", found \"traverse-session/2\"");
  EXPECT_EQ(error_of("{\"streams\":{" + std::string(kAccel) + "}}"),
            "line 1: missing member \"format\" (expected \"traverse-session/1\")");
  EXPECT_EQ(error_of("{\"format\":1}"), "line 1, format: expected a string, found the number 1");
}

TEST(NativeSession, MalformedJson) {
  EXPECT_EQ(error_of(""), "line 1: expected a JSON object, found an empty document");
  EXPECT_EQ(error_of("  \n "), "line 1: expected a JSON object, found an empty document");
  EXPECT_EQ(error_of("[1,2]"), "line 1: expected a JSON object at the top level, found an array");
  EXPECT_EQ(error_of(document("") + " {}"),
            "line 2: malformed JSON: content after the top-level object");
  const std::string missing_comma =
      document("", R"("accelerometer":{"t":[0,1 2],"x":[1,2],"y":[1,2],"z":[1,2]})");
  EXPECT_EQ(error_of(missing_comma).substr(0, 41), "line 2, streams.accelerometer.t[2]: malfo");
  EXPECT_EQ(
      error_of("{\"format\":\"traverse-session/1\",\n\"streams\":{\"accelerometer\":{\"t\":[0,1"),
      "line 2: malformed JSON: the input ends before every object and array is closed "
      "(truncated?)");
  EXPECT_EQ(error_of(document("\"id\":\"a\x01b\"")),
            "line 3: malformed JSON: a control character (a byte below 0x20) that is not escaped "
            "(is this a binary file?)");
  EXPECT_EQ(error_of("{\"format\":\"traverse-session/1\",\n\"id\":\"abc}"),
            "line 2: malformed JSON: a string is not closed");
  EXPECT_EQ(error_of(document("\"id\":\"caf\xc3(\"")), "line 3: malformed JSON: invalid UTF-8");
  EXPECT_EQ(error_of(document("\"id\":tru")),
            "line 3, id: expected a string, found the unquoted word \"tru\"");
  EXPECT_EQ(
      error_of(document("", R"("accelerometer":{"t":[0,-],"x":[1,2],"y":[1,2],"z":[1,2]})")),
      "line 2, streams.accelerometer.t[1]: expected a number, found the malformed number \"-\"");
}

TEST(NativeSession, DeviceAndSubject) {
  EXPECT_EQ(error_of(document(R"("device":{"placement":"wrist"})")),
            "line 3, device.placement: expected one of belt, hand, pocket, bag, chest, ear, "
            "unknown, found \"wrist\"");
  EXPECT_EQ(error_of(document(R"("device":{"forward_axis":"y"})")),
            "line 3, device.forward_axis: expected one of +x, -x, +y, -y, +z, -z, found \"y\"");
  EXPECT_EQ(error_of(document(R"("subject":{"height_m":178})")),
            "line 3, subject.height_m: expected a body height in metres between 0.5 and 2.5, "
            "found 178");
  EXPECT_EQ(error_of(document(R"("subject":{"leg_length_m":-1})")),
            "line 3, subject.leg_length_m: expected a leg length in metres between 0.25 and 1.4, "
            "found -1");
  // 1.45 m was read here and then refused by the step model, failing the job after a 201.
  EXPECT_EQ(error_of(document(R"("subject":{"leg_length_m":1.45})")),
            "line 3, subject.leg_length_m: expected a leg length in metres between 0.25 and 1.4, "
            "found 1.45");
  EXPECT_EQ(error_of(document(R"("subject":{"height_m":"1.8"})")),
            "line 3, subject.height_m: expected a body height in metres, found a string \"1.8\"");
  EXPECT_EQ(error_of(document(R"("device":[])")),
            "line 3, device: expected an object, found an array");
}

// The reader and the step model agree on a walker's sizes: whatever the reader accepts, the
// model takes, and the rest is refused at upload, not by a failing job after the 201.
TEST(NativeSession, SizesReadAreSizesTheStepModelTakes) {
  auto model_takes = [](double height, double leg) {
    try {
      traverse::engine::seed_step_model(height, leg);
      return true;
    } catch (const std::invalid_argument&) {
      return false;
    }
  };
  const double nan = traverse::engine::kNaN;
  for (int cm = 10; cm <= 300; ++cm) {
    const std::string m = std::to_string(cm / 100.0);
    EXPECT_EQ(error_of(document(R"("subject":{"height_m":)" + m + "}")) == "accepted",
              model_takes(cm / 100.0, nan))
        << "height " << m;
    EXPECT_EQ(error_of(document(R"("subject":{"leg_length_m":)" + m + "}")) == "accepted",
              model_takes(nan, cm / 100.0))
        << "leg length " << m;
  }
}

TEST(NativeSession, T0) {
  EXPECT_EQ(error_of(document(R"("t0":"2026-11-20T09:30:00")")),
            "line 3, t0: expected an ISO 8601 UTC time like 2026-11-20T09:30:00Z, found "
            "\"2026-11-20T09:30:00\": expected a UTC offset (Z, +hh:mm or -hh:mm) at character "
            "20, found the end");
  EXPECT_EQ(error_of(document(R"("t0":1795167000)")),
            "line 3, t0: expected a string, found the number 1795167000");
}

TEST(NativeSession, ControlPoints) {
  EXPECT_EQ(error_of(document(R"("control_points":[{"t":1,"lat":123,"lon":0}])")),
            "line 3, control_points[0].lat: expected a latitude in degrees between -90 and 90, "
            "found 123");
  EXPECT_EQ(error_of(document("\"control_points\":[{\"t\":1,\"lat\":1,\"lon\":0},\n{\"t\":2,"
                              "\"lat\":1}]")),
            "line 4, control_points[1]: missing member \"lon\" (t, lat and lon are required)");
  EXPECT_EQ(error_of(document(R"("control_points":[{"t":1,"lat":1,"lon":0,"floor":1.5}])")),
            "line 3, control_points[0].floor: expected an integer floor number, found the number "
            "1.5");
  EXPECT_EQ(error_of(document(R"("control_points":[{"t":1,"lat":1,"lon":0,"sigma_m":0}])")),
            "line 3, control_points[0].sigma_m: expected a positive standard deviation in metres, "
            "found 0");
  EXPECT_EQ(error_of(document(R"("control_points":[5])")),
            "line 3, control_points[0]: expected an object, found the number 5");
  EXPECT_EQ(error_of(document(R"("control_points":{})")),
            "line 3, control_points: expected an array of objects, found an object");
}

TEST(NativeSession, Calibration) {
  EXPECT_EQ(error_of(document(R"("calibration":{"mag_offset":[1,2,3]})")),
            "line 3, calibration: unknown member \"mag_offset\" (known: mag_offset_ut, "
            "mag_soft_iron, gyro_bias_rad_s, gyro_bias_removed, declination_deg, "
            "misalignment_deg)");
  EXPECT_EQ(error_of(document(R"("calibration":{"gyro_bias_removed":1})")),
            "line 3, calibration.gyro_bias_removed: expected true or false, found the number 1");
  EXPECT_EQ(error_of(document(R"("calibration":{"mag_offset_ut":[1,2]})")),
            "line 3, calibration.mag_offset_ut: expected an array of 3 numbers, found 2");
  EXPECT_EQ(error_of(document(R"("calibration":{"gyro_bias_rad_s":[1,2,"z"]})")),
            "line 3, calibration.gyro_bias_rad_s[2]: expected a number, found a string \"z\"");
  EXPECT_EQ(error_of(document(R"("calibration":{"mag_soft_iron":[[1,0,0],[0,1,0]]})")),
            "line 3, calibration.mag_soft_iron: expected 9 numbers or 3 rows of 3 numbers, found "
            "2 rows");
  EXPECT_EQ(error_of(document(R"("calibration":{"mag_soft_iron":[[1,0,0],[0,1],[0,0,1]]})")),
            "line 3, calibration.mag_soft_iron[1]: expected an array of 3 numbers, found 2");
  EXPECT_EQ(error_of(document(R"("calibration":{"mag_soft_iron":[1,2,3,4,5,6,7,8]})")),
            "line 3, calibration.mag_soft_iron: expected 9 numbers or 3 rows of 3 numbers, found "
            "8 numbers");
  EXPECT_EQ(
      error_of(document(R"("calibration":{"mag_soft_iron":[[1,0,0],2,[0,0,1]]})")),
      "line 3, calibration.mag_soft_iron[1]: expected a row of 3 numbers, found the number 2");
  EXPECT_EQ(error_of(document(R"("calibration":{"declination_deg":200})")),
            "line 3, calibration.declination_deg: expected an angle in degrees between -180 and "
            "180, found 200");
}

TEST(NativeSession, DuplicateTopLevelMember) {
  EXPECT_EQ(error_of(document(R"("id":"a","id":"b")")), "line 3: duplicate member \"id\"");
}

// --- writer --------------------------------------------------------------------------------

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) && std::isnan(b[i])) continue;
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

Session varied_session() {
  Session s;
  s.format = "traverse-session/1";
  s.id = "id with \"quotes\" and \\ and \n";
  s.t0_unix = 1795167000.1;
  s.device = {"pns-17", "Model ü", traverse::engine::DevicePlacement::pocket, "-x"};
  s.subject = {"walker", 1.78, 0.92};
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-20, 20);
  const double specials[] = {
      0.0,     -0.0,    0.1 + 0.2,    1e300, -1e-300, 5e-324, std::numeric_limits<double>::max(),
      1.0 / 3, 9.80665, 123456789.125};
  for (auto* v : {&s.accelerometer, &s.gyroscope, &s.magnetometer}) {
    for (int i = 0; i < 500; ++i) {
      v->t.push_back(i * 0.01);
      v->x.push_back(u(rng));
      v->y.push_back(specials[i % 10]);
      v->z.push_back(std::ldexp(u(rng), i % 40 - 20));
    }
  }
  for (int i = 0; i < 10; ++i) {
    s.barometer.t.push_back(i * 0.25);
    s.barometer.pressure_hpa.push_back(976.2 + i * 0.013);
  }
  const double nan = traverse::engine::kNaN;
  s.gnss.t = {1, 2, 3};
  s.gnss.lat = {49.461269, -89.999999, 0};
  s.gnss.lon = {11.111049, 179.5, -180};
  s.gnss.alt = {346, nan, -12.5};
  s.gnss.h_acc_m = {9, 10, nan};
  s.gnss.v_acc_m = {nan, nan, nan};
  s.gnss.speed_mps = {0.1, 0, nan};
  s.gnss.course_deg = {79.5, nan, 359.9};
  traverse::engine::ControlPoint a;
  a.t = 61.4235;
  a.lat = 49.461316433032;
  a.lon = 11.11096444258;
  a.floor = -2;
  a.name = "POSI 1";
  traverse::engine::ControlPoint b;
  b.t = 70;
  b.lat = 1;
  b.lon = 2;
  b.alt = 3;
  b.sigma_m = 0.3;
  s.control_points = {a, b};
  s.calibration.mag_offset_ut = std::array<double, 3>{1.5, -2.25, 3e-5};
  s.calibration.mag_soft_iron = std::array<double, 9>{1, 0.1, 0, 0.1, 1.2, 0, 0, 0, 0.9};
  s.calibration.gyro_bias_rad_s = std::array<double, 3>{0.001, -0.002, 0.003};
  s.calibration.declination_deg = 3.17;
  s.calibration.misalignment_deg = -7.5;
  s.gyroscope_bias_removed = true;
  return s;
}

}  // namespace

TEST(NativeSessionWriter, RoundTripIsBitIdentical) {
  const Session s = varied_session();
  const std::string bytes = write_native_session(s);
  const ParsedSession p = parse_native_session(bytes);
  const Session& r = p.session;
  EXPECT_TRUE(p.notes.empty());
  EXPECT_EQ(r.format, s.format);
  EXPECT_EQ(r.id, s.id);
  ASSERT_TRUE(r.t0_unix);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(*r.t0_unix), std::bit_cast<std::uint64_t>(*s.t0_unix));
  EXPECT_EQ(r.device.id, s.device.id);
  EXPECT_EQ(r.device.model, s.device.model);
  EXPECT_EQ(r.device.placement, s.device.placement);
  EXPECT_EQ(r.device.forward_axis, s.device.forward_axis);
  EXPECT_EQ(r.subject.id, s.subject.id);
  EXPECT_EQ(r.subject.height_m, s.subject.height_m);
  EXPECT_EQ(r.subject.leg_length_m, s.subject.leg_length_m);
  const std::pair<const traverse::engine::Vec3Series*, const traverse::engine::Vec3Series*> vec3[] =
      {{&s.accelerometer, &r.accelerometer},
       {&s.gyroscope, &r.gyroscope},
       {&s.magnetometer, &r.magnetometer}};
  for (const auto& [a, b] : vec3) {
    EXPECT_TRUE(same_bits(a->t, b->t));
    EXPECT_TRUE(same_bits(a->x, b->x));
    EXPECT_TRUE(same_bits(a->y, b->y));  // includes -0.0, 5e-324 and DBL_MAX
    EXPECT_TRUE(same_bits(a->z, b->z));
  }
  EXPECT_TRUE(same_bits(s.barometer.t, r.barometer.t));
  EXPECT_TRUE(same_bits(s.barometer.pressure_hpa, r.barometer.pressure_hpa));
  for (auto column :
       {&traverse::engine::GnssSeries::t, &traverse::engine::GnssSeries::lat,
        &traverse::engine::GnssSeries::lon, &traverse::engine::GnssSeries::alt,
        &traverse::engine::GnssSeries::h_acc_m, &traverse::engine::GnssSeries::v_acc_m,
        &traverse::engine::GnssSeries::speed_mps, &traverse::engine::GnssSeries::course_deg})
    EXPECT_TRUE(same_bits(s.gnss.*column, r.gnss.*column));
  ASSERT_EQ(r.control_points.size(), 2u);
  EXPECT_EQ(r.control_points[0].t, 61.4235);
  EXPECT_EQ(r.control_points[0].floor, -2);
  EXPECT_EQ(r.control_points[0].name, "POSI 1");
  EXPECT_EQ(r.control_points[0].sigma_m, 0.5);
  EXPECT_TRUE(std::isnan(r.control_points[0].alt));
  EXPECT_EQ(r.control_points[1].alt, 3.0);
  EXPECT_EQ(r.control_points[1].sigma_m, 0.3);
  EXPECT_FALSE(r.control_points[1].floor);
  EXPECT_EQ(r.calibration.mag_offset_ut, s.calibration.mag_offset_ut);
  EXPECT_EQ(r.calibration.mag_soft_iron, s.calibration.mag_soft_iron);
  EXPECT_EQ(r.calibration.gyro_bias_rad_s, s.calibration.gyro_bias_rad_s);
  EXPECT_EQ(r.calibration.declination_deg, s.calibration.declination_deg);
  EXPECT_EQ(r.calibration.misalignment_deg, s.calibration.misalignment_deg);
  EXPECT_TRUE(r.gyroscope_bias_removed);
  // Writing what was read gives the same bytes.
  EXPECT_EQ(write_native_session(r), bytes);
}

TEST(NativeSessionWriter, ShortestNumbersAndNullForMissingGnss) {
  Session s;
  s.accelerometer = {{0, 0.01}, {0.1, -0.0}, {9.81, 1e21}, {1, 2}};
  s.gnss.t = {5};
  s.gnss.lat = {49.5};
  s.gnss.lon = {11.25};
  s.gnss.alt = {traverse::engine::kNaN};
  s.gnss.h_acc_m = {3};
  const std::string bytes = write_native_session(s);
  EXPECT_NE(bytes.find(R"("accelerometer":{)"
                       "\n"
                       R"("t":[0,0.01],)"
                       "\n"
                       R"("x":[0.1,-0],)"
                       "\n"
                       R"("y":[9.81,1e+21],)"),
            std::string::npos)
      << bytes;
  // alt all NaN and the empty columns are left out; nothing else is invented.
  EXPECT_NE(bytes.find(R"("gnss":{)"
                       "\n"
                       R"("t":[5],)"
                       "\n"
                       R"("lat":[49.5],)"
                       "\n"
                       R"("lon":[11.25],)"
                       "\n"
                       R"("h_acc_m":[3]})"),
            std::string::npos)
      << bytes;
  s.gnss.t.push_back(6);
  s.gnss.lat.push_back(49.6);
  s.gnss.lon.push_back(11.3);
  s.gnss.h_acc_m.push_back(traverse::engine::kNaN);
  s.gnss.alt.push_back(300);
  const std::string two = write_native_session(s);
  EXPECT_NE(two.find(R"("alt":[null,300],)"
                     "\n"
                     R"("h_acc_m":[3,null]})"),
            std::string::npos)
      << two;
}

TEST(NativeSessionWriter, RefusesWhatTheFormatCannotCarry) {
  auto message = [](const Session& s) {
    try {
      write_native_session(s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("written");
  };
  Session s;
  s.accelerometer = {{0, 1}, {0, traverse::engine::kNaN}, {0, 0}, {0, 0}};
  EXPECT_EQ(message(s),
            "streams.accelerometer.x[1]: NaN cannot be written (JSON numbers are finite)");
  s.accelerometer.x[1] = 0;
  s.accelerometer.z.pop_back();
  EXPECT_EQ(message(s), "streams.accelerometer: t has 2 values, z has 1");
  s.accelerometer.z.push_back(0);
  s.device.placement = traverse::engine::DevicePlacement::back_pocket;  // only the simulator has it
  EXPECT_EQ(message(s),
            "device.placement: \"back-pocket\" is not a value traverse-session/1 allows");
  s.device.placement = traverse::engine::DevicePlacement::hand;
  s.gnss = {{1}, {2}, {3}, {std::numeric_limits<double>::infinity()}, {}, {}, {}, {}};
  EXPECT_EQ(message(s),
            "streams.gnss.alt[0]: infinity cannot be written (JSON numbers are finite)");
}
