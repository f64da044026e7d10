#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "api/getsensordata.hpp"
#include "tests/data_dir.hpp"
#include "tests/unit/api_parse_error_of.hpp"

using traverse::api::parse_getsensordata;
using traverse::api::ParsedSession;
using traverse::api::ParseError;
using traverse::engine::Session;

namespace {

// Lines 1-3 header, then records; the GNSS fix is logged twice, as the app does.
constexpr const char* kLog =
    "% LogFile created by the 'GetSensorData' App for Android.\n"
    "% Date of creation: Wed Jun 14 10:00:58 GMT+02:00 2023\n"
    "% Model:                   \tSM-A520F\n"
    "\n"
    "MAGN;0.0527;65093.5402;-2.10000;-34.14000;-45.42000;0\n"
    "GYRO;0.0536;65093.5461;-0.78496;-0.53878;0.09835;3\n"
    "ACCE;0.0542;65093.5471;-1.01514;8.26000;6.21535;3\n"
    "AHRS;0.0547;65093.5471;49.975651;11.576796;-16.530445;0.42904782;0.03004867;-0.08747417;3\n"
    "GYRO;0.0553;65093.5561;-0.70433;-0.48197;-0.01649;3\n"
    "PRES;0.1198;65093.6620;976.2273;3\n"
    "GNSS;0.9633;1686729678.0000;49.461269;11.111049;346.000;79.500;9.0;0.1;22;19\n"
    "GNSS;0.9732;1686729678.0000;49.461269;11.111049;346.000;79.500;9.0;0.1;22;19\n"
    "WIFI;1.0;1.0;eduroam;00:11:22:33:44:55;2412;-71\n"
    "GNSS;1.9308;1686729679.0000;49.461268;11.111051;346.000;0.000;8.5;0.0;23;21\n"
    "ACCE;2.0000;65095.5;0.5;9.5;1.25;3\n"
    "POSI;61.4235;1;49.461316433032;11.110964442580;0;100\n"
    "POSI;68.0502;2;49.461275602490;11.110988346746;-2;100\n"
    "AHRS;0.0548;65093.5471;49.9;11.5;-16.5;0.4;0.03;-0.08;3\n";

std::string error_of(const std::string& text) {
  return traverse::test::parse_error_of([&] { parse_getsensordata(text); });
}

}  // namespace

TEST(GetSensorData, HandWrittenLog) {
  const ParsedSession p = parse_getsensordata(kLog);
  const Session& s = p.session;
  EXPECT_EQ(s.format, "getsensordata");
  EXPECT_TRUE(s.gyroscope_bias_removed);  // GYRO is Android's calibrated gyroscope
  EXPECT_EQ(s.device.model, "SM-A520F");
  EXPECT_EQ(to_string(s.device.placement), "hand");
  EXPECT_EQ(s.device.forward_axis, "+y");
  ASSERT_EQ(s.accelerometer.size(), 2u);
  EXPECT_EQ(s.accelerometer.t[0], 0.0542);  // AppTimestamp, not the sensor's clock
  EXPECT_EQ(s.accelerometer.x[0], -1.01514);
  EXPECT_EQ(s.accelerometer.z[1], 1.25);
  ASSERT_EQ(s.gyroscope.size(), 2u);
  EXPECT_EQ(s.gyroscope.y[1], -0.48197);
  ASSERT_EQ(s.magnetometer.size(), 1u);
  EXPECT_EQ(s.magnetometer.z[0], -45.42);
  ASSERT_EQ(s.barometer.size(), 1u);
  EXPECT_EQ(s.barometer.pressure_hpa[0], 976.2273);
  ASSERT_EQ(s.gnss.size(), 2u);  // the repeated fix is kept once, with its first AppTimestamp
  EXPECT_EQ(s.gnss.t[0], 0.9633);
  EXPECT_EQ(s.gnss.lat[0], 49.461269);
  EXPECT_EQ(s.gnss.lon[1], 11.111051);
  EXPECT_EQ(s.gnss.alt[0], 346.0);
  EXPECT_EQ(s.gnss.h_acc_m[1], 8.5);
  EXPECT_EQ(s.gnss.course_deg[0], 79.5);
  EXPECT_EQ(s.gnss.speed_mps[0], 0.1);
  EXPECT_TRUE(std::isnan(s.gnss.v_acc_m[0]));
  ASSERT_EQ(s.control_points.size(), 2u);
  EXPECT_EQ(s.control_points[0].name, "POSI 1");
  EXPECT_EQ(s.control_points[0].t, 61.4235);
  EXPECT_EQ(s.control_points[0].lat, 49.461316433032);
  EXPECT_EQ(s.control_points[0].lon, 11.11096444258);
  EXPECT_EQ(s.control_points[0].sigma_m, 0.5);
  EXPECT_EQ(s.control_points[1].floor, -2);
  EXPECT_TRUE(std::isnan(s.control_points[1].alt));
  // t0 = UTC of the first fix − its AppTimestamp.
  ASSERT_TRUE(s.t0_unix);
  EXPECT_DOUBLE_EQ(*s.t0_unix, 1686729678.0 - 0.9633);
  ASSERT_EQ(p.notes.size(), 3u);
  EXPECT_EQ(p.notes[0], "skipped 2 AHRS, 1 WIFI records (not used by the engine)");
  EXPECT_EQ(p.notes[1], "dropped 1 repeated GNSS records (the app logs each fix twice)");
  EXPECT_EQ(p.notes[2], "t0 from the first GNSS fix: 2023-06-14T08:01:17.0367Z");
}

TEST(GetSensorData, T0FromCreationDateWithoutFix) {
  const std::string log =
      "% Date of creation: Wed Jun 14 10:00:58 GMT+02:00 2023\r\n"
      "ACCE;0.0542;65093.5471;-1.01514;8.26000;6.21535;3\r\n";
  const ParsedSession p = parse_getsensordata(log);
  ASSERT_TRUE(p.session.t0_unix);
  EXPECT_EQ(*p.session.t0_unix, 1686729658.0);       // 08:00:58 UTC
  EXPECT_EQ(p.session.accelerometer.z[0], 6.21535);  // the '\r' is not part of the number
  EXPECT_EQ(p.notes.back(), "t0 from the header's creation date: 2023-06-14T08:00:58Z");

  const ParsedSession named =
      parse_getsensordata("% Date of creation: Wed Jun 14 10:00:58 CEST 2023\nACCE;0;0;1;2;3;3\n");
  EXPECT_FALSE(named.session.t0_unix);
  EXPECT_EQ(named.notes.back(),
            "t0 unknown: the header's creation date is not readable: the time zone \"CEST\" is "
            "not GMT or UTC");
  const ParsedSession none = parse_getsensordata("ACCE;0;0;1;2;3;3");  // no final newline
  EXPECT_EQ(none.session.accelerometer.size(), 1u);
  EXPECT_EQ(none.notes.back(), "t0 unknown: no GNSS fix and no \"% Date of creation\" header line");
}

TEST(GetSensorData, BadRecordsNameLineTypeAndField) {
  const std::string head = "% header\nACCE;0.1;0;1;2;3;3\n";
  EXPECT_EQ(error_of(head + "GYRO;0.2;65093.5;-0.78;abc;0.09;3\n"),
            "line 3 (GYRO): field 4 (Gyr_Y): expected a number, found \"abc\"");
  EXPECT_EQ(error_of(head + "ACCE;0.2;65093.5;;1;2;3\n"),
            "line 3 (ACCE): field 3 (Acc_X): expected a number, found an empty field");
  EXPECT_EQ(error_of(head + "MAGN;0.2;65093.5;1;2\n"),
            "line 3 (MAGN): expected at least 6 fields (up to Mag_Z), found 5");
  EXPECT_EQ(error_of(head + "PRES;x;1;976\n"),
            "line 3 (PRES): field 1 (AppTimestamp): expected a number, found \"x\"");
  EXPECT_EQ(error_of(head + "ACCE;0.2;0;1e999;2;3;3\n"),
            "line 3 (ACCE): field 3 (Acc_X): expected a number, found \"1e999\" (out of double "
            "range)");
  EXPECT_EQ(error_of(head + "GNSS;1;1686729678;95.5;11.1;346;0;9;0;22;19\n"),
            "line 3 (GNSS): field 3 (Latit): expected a latitude in degrees between -90 and 90, "
            "found \"95.5\"");
  EXPECT_EQ(error_of(head + "GNSS;1;1686729678;49.5;11.1;346;0;9;fast;22;19\n"),
            "line 3 (GNSS): field 8 (Speed): expected a number, found \"fast\"");
  EXPECT_EQ(error_of(head + "POSI;61.4;1;49.46;11.11;ground;100\n"),
            "line 3 (POSI): field 5 (floor ID): expected an integer floor between -100 and 500, "
            "found \"ground\"");
  // A floor no building has: counting storeys from it would overflow.
  EXPECT_EQ(error_of(head + "POSI;61.4;1;49.46;11.11;2147483647;100\n"),
            "line 3 (POSI): field 5 (floor ID): expected an integer floor between -100 and 500, "
            "found \"2147483647\"");
  EXPECT_EQ(error_of(head + "POSI;61.4;1;49.46;181;0;100\n"),
            "line 3 (POSI): field 4 (Longitude): expected a longitude in degrees between -180 and "
            "180, found \"181\"");
  EXPECT_EQ(error_of(head + "POSI;61.4;first;49.46;11.11;0;100\n"),
            "line 3 (POSI): field 2 (Counter): expected an integer landmark counter, found "
            "\"first\"");
  EXPECT_EQ(error_of(head + "hello world\n"),
            "line 3: expected a record like \"ACCE;...\" or a \"%\" comment, found \"hello "
            "world\"");
  EXPECT_EQ(error_of("% only a header\nGYRO;0;0;1;2;3;3\n"),
            "no ACCE records: a GetSensorData log needs the accelerometer");
}

// The app killed mid-write leaves a last line cut short: that record is dropped and said, the
// rest kept; the same line followed by a newline (more was written after it) is an error.
TEST(GetSensorData, ALastLineCutShortIsDroppedAndSaid) {
  const std::string head =
      "% header\nACCE;0.1;0;1;2;3;3\nPRES;0.15;0;976.5;3\nACCE;0.2;0;1;2;3;3\n";
  for (const std::string cut :
       {"ACCE;0.3;0;1.5", "PRES;0.3;0;", "GYRO;0.3;0;1;2;3e", "POSI;61.4;1;49.46"}) {
    const auto parsed = parse_getsensordata(head + cut);
    EXPECT_EQ(parsed.session.accelerometer.size(), 2u) << cut;
    EXPECT_EQ(parsed.session.barometer.size(), 1u) << cut;
    EXPECT_TRUE(parsed.session.control_points.empty()) << cut;
    ASSERT_FALSE(parsed.notes.empty());
    EXPECT_EQ(parsed.notes.front().rfind("dropped the last line, cut short with no newline after "
                                         "it: line 5",
                                         0),
              0u)
        << parsed.notes.front();
    EXPECT_EQ(error_of(head + cut + "\nACCE;0.4;0;1;2;3;3\n").rfind("line 5", 0), 0u) << cut;
  }
  EXPECT_EQ(parse_getsensordata(head + "ACCE;0.3;0;1;2;3;3").session.accelerometer.size(), 3u);
  EXPECT_EQ(parse_getsensordata(head + "ACCE;0.3;0;1;2").notes.front(),
            "dropped the last line, cut short with no newline after it: line 5 (ACCE): expected at "
            "least 6 fields (up to Acc_Z), found 5");
}

TEST(GetSensorData, ErrorCarriesStructuredLocation) {
  try {
    parse_getsensordata("ACCE;0.1;0;1;2;3;3\nGYRO;0.2;0;1;2;zz;3\n");
    FAIL() << "accepted a bad number";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where.line, 2u);
    EXPECT_EQ(e.where.record, "GYRO");
    EXPECT_EQ(e.where.field, "field 5 (Gyr_Z)");
    EXPECT_EQ(e.where.byte_offset, 19u + 15u);  // "GYRO;0.2;0;1;2;" is 15 bytes, then "zz"
    EXPECT_EQ(e.detail, "expected a number, found \"zz\"");
  }
}

// The IPIN 2023 track 3 training logs, counted independently with grep/uniq.
TEST(GetSensorData, Ipin2023Track3Files) {
  const auto dir = traverse::testing::shared_data_dir();
  if (!dir || !std::filesystem::is_directory(*dir / "ipin2023-t3"))
    GTEST_SKIP() << "shared data not found (set TRAVERSE_DATA): skipping the IPIN 2023 logs";
  struct Expected {
    const char* name;
    std::size_t acce, gyro, magn, pres, gnss, posi;
  };
  const Expected files[] = {
      {"Trial01_repetition01", 11521, 23048, 11522, 1440, 243, 14},
      {"Trial01_repetition03", 10052, 10052, 10052, 2010, 197, 14},
      {"Trial02_repetition01", 9239, 18476, 9241, 1155, 195, 12},
      {"Trial02_repetition03", 9615, 9615, 9615, 1923, 195, 12},
      {"Trial03_repetition01", 10465, 20936, 10466, 1307, 220, 14},
      {"Trial03_repetition03", 11154, 11154, 11154, 2231, 223, 14},
      {"Trial21_repetition01", 7457, 7457, 7457, 1492, 56, 10},
      {"Trial21_repetition03", 7595, 15189, 7595, 844, 68, 10},
      {"Trial22_repetition01", 7976, 15956, 7976, 997, 161, 12},
      {"Trial22_repetition03", 7651, 7651, 7651, 1530, 137, 12},
      {"Trial23_repetition01", 7303, 14603, 7302, 914, 107, 12},
      {"Trial23_repetition03", 7135, 7135, 7135, 1427, 82, 12},
      {"Trial52_repetition01", 12352, 12352, 12352, 2471, 267, 12},
  };
  for (const Expected& f : files) {
    SCOPED_TRACE(f.name);
    const auto path =
        *dir / "ipin2023-t3" / (std::string("IPIN2023_T3_Training") + f.name + ".txt");
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in) << path;
    std::stringstream buffer;
    buffer << in.rdbuf();
    const ParsedSession p = parse_getsensordata(buffer.str());
    const Session& s = p.session;
    EXPECT_EQ(s.accelerometer.size(), f.acce);
    EXPECT_EQ(s.gyroscope.size(), f.gyro);
    EXPECT_EQ(s.magnetometer.size(), f.magn);
    EXPECT_EQ(s.barometer.size(), f.pres);
    EXPECT_EQ(s.gnss.size(), f.gnss);
    EXPECT_EQ(s.control_points.size(), f.posi);
    EXPECT_TRUE(s.device.model == "SM-A520F" || s.device.model == "SM-G930F") << s.device.model;
    ASSERT_TRUE(s.t0_unix);
    // Recorded 14-15 June 2023.
    EXPECT_GT(*s.t0_unix, 1686700800.0);
    EXPECT_LT(*s.t0_unix, 1686873600.0);
    ASSERT_FALSE(s.control_points.empty());
    EXPECT_EQ(s.control_points.front().name, "POSI 1");
    EXPECT_NEAR(s.control_points.front().t, 61, 15);  // the first landmark, about 61 s in
    EXPECT_NE(p.notes.front().find(std::to_string(f.acce) + " AHRS"), std::string::npos)
        << p.notes.front();
  }
}

TEST(GetSensorData, Trial52HasTwoFloors) {
  const auto dir = traverse::testing::shared_data_dir();
  if (!dir || !std::filesystem::is_directory(*dir / "ipin2023-t3"))
    GTEST_SKIP() << "shared data not found (set TRAVERSE_DATA): skipping the IPIN 2023 logs";
  std::ifstream in(*dir / "ipin2023-t3" / "IPIN2023_T3_TrainingTrial52_repetition01.txt");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const Session s = parse_getsensordata(buffer.str()).session;
  int basement = 0, ground = 0;
  for (const auto& cp : s.control_points) {
    ASSERT_TRUE(cp.floor);
    basement += *cp.floor == -2;
    ground += *cp.floor == 0;
  }
  EXPECT_EQ(basement, 8);
  EXPECT_EQ(ground, 4);
}
