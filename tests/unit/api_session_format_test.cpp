#include <gtest/gtest.h>

#include "api/session_format.hpp"

using traverse::api::detect_format;
using traverse::api::parse_session;
using traverse::api::ParseError;

namespace {

std::string detect_error(std::string_view bytes) {
  try {
    return "detected " + detect_format(bytes);
  } catch (const ParseError& e) {
    return e.what();
  }
}

constexpr const char* kNative =
    R"({"format":"traverse-session/1","streams":{"accelerometer":{"t":[0],"x":[1],"y":[2],"z":[3]}}})";

}  // namespace

TEST(SessionFormat, Detects) {
  EXPECT_EQ(detect_format(kNative), "native");
  EXPECT_EQ(detect_format("\xef\xbb\xbf \n {\"format\":1}"), "native");
  EXPECT_EQ(detect_format("% LogFile created by the 'GetSensorData' App\n"), "getsensordata");
  EXPECT_EQ(detect_format("ACCE;0.1;0;1;2;3;3\n"), "getsensordata");
}

TEST(SessionFormat, DetectsSensorLogger) {
  EXPECT_EQ(detect_format(std::string_view("PK\x03\x04\x14\x00", 6)), "sensorlogger-zip");
  EXPECT_EQ(detect_format("[{\"sensor\":\"Accelerometer\"}]"), "sensorlogger-json");
  EXPECT_EQ(detect_format("\xef\xbb\xbf[\n  {\n    \"time\": \"1\", \"sensor\": \"Gravity\"}]"),
            "sensorlogger-json");
  EXPECT_EQ(detect_format(kNative), "native");  // a JSON object stays native
}

TEST(SessionFormat, ParsesSensorLoggerByNameOrDetection) {
  const std::string json =
      R"([{"sensor":"TotalAcceleration","time":"1700000000000000000","x":"1","y":"2","z":"3"}])";
  EXPECT_EQ(parse_session(json).session.format, "sensorlogger-json");
  EXPECT_EQ(parse_session(json, "sensorlogger").session.accelerometer.z[0], 3.0);
  EXPECT_EQ(parse_session(json, "sensorlogger-json").session.accelerometer.size(), 1u);
  EXPECT_THROW(parse_session(json, "sensorlogger-zip"), ParseError);  // not a zip archive
}

TEST(SessionFormat, UnrecognisedSaysWhatItSaw) {
  EXPECT_EQ(detect_error(""), "unrecognised format: the input is empty");
  EXPECT_EQ(detect_error(" \n\t"), "unrecognised format: the input is only white space");
  EXPECT_EQ(detect_error("[{\"time\":\"1\"},{\"sensor\":\"Gyroscope\"}]"),
            "unrecognised format: expected a traverse-session/1 JSON object, a GetSensorData log "
            "or a Sensor Logger export (zip or JSON), found \"[{\\\"time\\\":\\\"1\\\"},{\\\"\"... "
            "(a JSON array, not an object)");
  EXPECT_EQ(detect_error("time,seconds_elapsed,z,y,x\n"),
            "unrecognised format: expected a traverse-session/1 JSON object, a GetSensorData log "
            "or a Sensor Logger export (zip or JSON), found \"time,seconds_ela\"... (one CSV of "
            "a Sensor Logger export: give the export's zip)");
}

TEST(SessionFormat, ParsesByNameOrDetection) {
  EXPECT_EQ(parse_session(kNative).session.format, "traverse-session/1");
  EXPECT_EQ(parse_session(kNative, "native").session.accelerometer.z[0], 3.0);
  EXPECT_EQ(parse_session(std::string("\xef\xbb\xbf") + kNative, "traverse-session/1")
                .session.accelerometer.size(),
            1u);
  EXPECT_EQ(parse_session("ACCE;0.1;0;1;2;3;3\n").session.format, "getsensordata");
  EXPECT_EQ(parse_session("ACCE;0.1;0;1;2;3;3\n", "getsensordata").session.accelerometer.x[0], 1.0);
  try {
    parse_session(kNative, "gpx");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_STREQ(e.what(),
                 "unknown format \"gpx\": expected auto, native, traverse-session/1, "
                 "getsensordata, sensorlogger, sensorlogger-zip or sensorlogger-json");
  }
  // Asking for the wrong parser gives that parser's precise complaint, and what the bytes
  // look like instead.
  const auto error_as = [](std::string_view bytes, std::string_view format) -> std::string {
    try {
      parse_session(bytes, format);
    } catch (const ParseError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(error_as("ACCE;0.1;0;1;2;3;3\n", "native"),
            "line 1: malformed JSON: a missing or extra comma, colon, brace or bracket (the input "
            "looks like a GetSensorData log, not native: leave the format to be detected)");
  const std::string as_log = error_as(kNative, "getsensordata");
  EXPECT_EQ(as_log.rfind("line 1: expected a record like \"ACCE;...\" or a \"%\" comment", 0), 0u);
  EXPECT_TRUE(
      as_log.ends_with("(the input looks like a traverse-session/1 JSON object, not "
                       "getsensordata: leave the format to be detected)"))
      << as_log;
  EXPECT_NE(error_as(std::string_view("PK\x03\x04\x14\x00", 6), "sensorlogger-json")
                .find("(the input looks like a Sensor Logger zip export, not sensorlogger-json"),
            std::string::npos);
  // Bytes that look like nothing, or like the format asked for, keep the parser's word alone.
  EXPECT_EQ(error_as("hello", "native").find("looks like"), std::string::npos);
  EXPECT_EQ(error_as("{\"format\":1", "traverse-session/1").find("looks like"), std::string::npos);
  EXPECT_EQ(error_as("[{\"sensor\":\"Gyroscope\"", "sensorlogger").find("looks like"),
            std::string::npos);
}
