#include <gtest/gtest.h>

#include <cmath>

#include "api/sensorlogger_push.hpp"
#include "tests/unit/api_sensorlogger_fixture.hpp"

using traverse::api::parse_sensorlogger_push;
using traverse::api::ParseError;
using traverse::api::PushAssembler;
using traverse::api::PushMessage;
using traverse::api::SensorSample;

namespace {

std::string error_of(std::string_view body) {
  try {
    parse_sensorlogger_push(body);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

// Message `id` holds one totalacceleration sample per 10 ms of [id·0.1 s, (id+1)·0.1 s).
std::string message(int id) {
  std::string payload;
  for (int k = 0; k < 10; ++k) {
    const long long t = 1'700'000'000'000'000'000LL + (id * 10 + k) * 10'000'000LL;
    payload += (payload.empty() ? "" : ",") +
               std::string("{\"name\":\"totalacceleration\",\"time\":") + std::to_string(t) +
               ",\"values\":{\"x\":" + std::to_string(id) + ",\"y\":0,\"z\":9.8},\"accuracy\":3}";
  }
  return "{\"messageId\":" + std::to_string(id) +
         ",\"sessionId\":\"s1\",\"deviceId\":\"d1\",\"payload\":[" + payload + "]}";
}

bool time_ordered(const std::vector<SensorSample>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i].time_ns < v[i - 1].time_ns) return false;
  return true;
}

}  // namespace

TEST(SensorLoggerPush, ParsesAMessage) {
  const PushMessage m = parse_sensorlogger_push(R"({"messageId": 7, "sessionId": "abc",
    "deviceId": "dev", "payload": [
      {"name": "accelerometer", "time": 1698501144401773000, "values": {"x": 1, "y": 2, "z": 3},
       "accuracy": 3},
      {"name": "location", "time": "1698501144401773001", "values": {"latitude": 47.1,
       "longitude": 8.5, "altitude": 400, "horizontalAccuracy": -1, "speed": null}},
      {"name": "barometer", "time": 1698501144401773002, "values": {"pressure": "1013.5",
       "relativeAltitude": 0}},
      {"name": "orientation", "time": 1698501144401773000, "values": {"qx": 0}},
      {"name": "battery", "time": 1698501144401773000, "values": {"batteryLevel": 0.5}}]})");
  EXPECT_EQ(m.message_id, 7);
  EXPECT_EQ(m.session_id, "abc");
  EXPECT_EQ(m.device_id, "dev");
  ASSERT_EQ(m.payload.size(), 3u);
  EXPECT_EQ(m.payload[0].time_ns, 1698501144401773000);
  EXPECT_EQ(m.payload[0].z, 3);
  EXPECT_EQ(m.payload[1].latitude, 47.1);
  EXPECT_EQ(m.payload[1].horizontal_accuracy, -1);  // as sent; the assembler makes it NaN
  EXPECT_TRUE(std::isnan(m.payload[1].speed));
  EXPECT_EQ(m.payload[2].pressure_hpa, 1013.5);
  EXPECT_EQ(m.unused.at("orientation"), 1u);
  EXPECT_EQ(m.unused.at("battery"), 1u);
}

TEST(SensorLoggerPush, PreciseErrors) {
  EXPECT_EQ(error_of(R"({"sessionId":"a","payload":[]})"),
            "messageId: expected an integer, found none");
  EXPECT_EQ(error_of(R"({"messageId":"x7","payload":[]})"),
            "line 1, messageId: expected an integer, found \"\\\"x7\\\"\"");
  EXPECT_EQ(error_of(R"({"messageId":1})"), "payload: expected an array of readings, found none");
  EXPECT_EQ(
      error_of(
          R"({"messageId":1,"payload":[{"name":"gyroscope","time":5,"values":{"x":1,"y":"a","z":2}}]})"),
      "line 1, payload[0].values.y: expected a number, found \"a\"");
  EXPECT_EQ(
      error_of(
          R"({"messageId":1,"payload":[{"name":"gyroscope","time":5,"values":{"x":1,"y":2}}]})"),
      "line 1, payload[0].values.z: expected a number, found none");
  EXPECT_EQ(
      error_of(R"({"messageId":1,"payload":[{"name":"gyroscope","values":{"x":1,"y":2,"z":3}}]})"),
      "line 1, payload[0].time: expected an integer (UTC epoch ns), found none");
  EXPECT_EQ(
      error_of(
          R"({"messageId":1,"payload":[{"name":"gyroscope","time":-9223372036854775808,"values":{"x":1,"y":2,"z":3}}]})"),
      "line 1, payload[0].time: expected an integer (UTC epoch ns), found "
      "\"-9223372036854775808\"");
  EXPECT_EQ(error_of(R"({"messageId":1,"payload":[{"time":5}]})"),
            "line 1, payload[0].name: expected a string, found none");
  EXPECT_NE(error_of(R"({"messageId":1,"payload":[)").find("malformed JSON"), std::string::npos);
  EXPECT_EQ(error_of("{\"messageId\":1,\n\"payload\":[\"\x1f\"]}"),
            "line 2: malformed JSON: a control character (a byte below 0x20) that is not escaped "
            "(is this a binary file?)");
  EXPECT_EQ(error_of("[]"),
            "line 1: expected a Sensor Logger push message (a JSON object), found \"[]\"");
}

TEST(SensorLoggerPush, DuplicatesAndReorderingGiveOneOrderedSession) {
  PushAssembler a;
  for (int id : {2, 0, 1, 3}) EXPECT_TRUE(a.add(parse_sensorlogger_push(message(id))));
  EXPECT_FALSE(a.add(parse_sensorlogger_push(message(1))));  // a repeat
  EXPECT_EQ(a.duplicates(), 1u);
  const traverse::engine::Session s = a.build();
  ASSERT_EQ(s.accelerometer.size(), 40u);
  for (std::size_t i = 1; i < s.accelerometer.size(); ++i)
    ASSERT_GT(s.accelerometer.t[i], s.accelerometer.t[i - 1]);
  EXPECT_EQ(s.accelerometer.x[15], 1);
  EXPECT_NEAR(s.accelerometer.t[39], 0.39, 1e-12);
  EXPECT_NEAR(*s.t0_unix, 1.7e9, 1e-6);
  EXPECT_EQ(s.id, "s1");
  EXPECT_EQ(s.device.id, "d1");
  EXPECT_THROW(
      a.add(parse_sensorlogger_push(R"({"messageId":9,"sessionId":"other","payload":[]})")),
      ParseError);
}

TEST(SensorLoggerPush, LiveReleaseWaitsForGapsThenGivesUp) {
  PushAssembler a;  // waits while at most 3 later messages are there
  a.add(parse_sensorlogger_push(message(0)));
  auto out = a.take_ready();
  EXPECT_EQ(out.size(), 10u);
  EXPECT_EQ(a.t0_ns(), 1'700'000'000'000'000'000LL);
  // Message 1 is late: 2, 3, 4 wait for it.
  for (int id : {2, 3, 4}) a.add(parse_sensorlogger_push(message(id)));
  EXPECT_TRUE(a.take_ready().empty());
  a.add(parse_sensorlogger_push(message(1)));
  out = a.take_ready();
  ASSERT_EQ(out.size(), 40u);
  EXPECT_TRUE(time_ordered(out));
  EXPECT_NEAR(out.front().t, 0.10, 1e-12);
  // Message 5 is lost: after 6, 7, 8, 9 (more than 3 later ones), it is given up.
  for (int id : {6, 7, 8}) a.add(parse_sensorlogger_push(message(id)));
  EXPECT_TRUE(a.take_ready().empty());
  a.add(parse_sensorlogger_push(message(9)));
  out = a.take_ready();
  ASSERT_EQ(out.size(), 40u);
  EXPECT_TRUE(time_ordered(out));
  EXPECT_EQ(a.lost_messages(), 1u);
  // When 5 arrives after all, its samples are older than what was released: dropped.
  a.add(parse_sensorlogger_push(message(5)));
  a.add(parse_sensorlogger_push(message(10)));
  out = a.take_ready();
  EXPECT_EQ(out.size(), 10u);
  EXPECT_EQ(a.late_samples(), 10u);
  EXPECT_EQ(out.front().kind, SensorSample::Kind::accelerometer);
  EXPECT_DOUBLE_EQ(out.front().x, 10);
  // The whole-session build has message 5 too.
  EXPECT_EQ(a.build().accelerometer.size(), 110u);
}

TEST(SensorLoggerPush, TakeRestGivesUpEveryGap) {
  PushAssembler a;
  for (int id : {1, 2}) a.add(parse_sensorlogger_push(message(id)));
  EXPECT_TRUE(a.take_ready().empty());  // message 0 may still come
  const auto out = a.take_rest();
  EXPECT_EQ(out.size(), 20u);
  EXPECT_EQ(a.lost_messages(), 1u);
  bool noted = false;
  for (const auto& n : a.notes()) noted |= n.find("messageId 1 to 2") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(SensorLoggerPush, AccelerometerPlusGravityLive) {
  PushAssembler a;
  a.add(parse_sensorlogger_push(R"({"messageId":0,"sessionId":"s","payload":[
    {"name":"accelerometer","time":1000,"values":{"x":0.5,"y":0,"z":0.1}},
    {"name":"gravity","time":1000,"values":{"x":0,"y":0,"z":9.8}},
    {"name":"gyroscope","time":1500,"values":{"x":0,"y":0,"z":0.2}},
    {"name":"location","time":1600,"values":{"latitude":1,"longitude":2,"horizontalAccuracy":-1}}]})"));
  const auto out = a.take_ready();
  ASSERT_EQ(out.size(), 3u);
  EXPECT_DOUBLE_EQ(out[0].z, 9.9);
  EXPECT_EQ(out[1].kind, SensorSample::Kind::gyroscope);
  EXPECT_NEAR(out[1].t, 500e-9, 1e-15);
  EXPECT_EQ(out[2].kind, SensorSample::Kind::gnss);
  EXPECT_TRUE(std::isnan(out[2].h_acc_m));
  EXPECT_DOUBLE_EQ(a.build().accelerometer.z[0], 9.9);
}

TEST(SensorLoggerPush, ReplayOfASimulatedWalk) {
  const traverse::engine::Session sim = traverse::testing::synthetic_walk(4);
  const auto messages = traverse::api::write_sensorlogger_push(sim, "sess", "dev", 0.5);
  ASSERT_EQ(messages.size(), 8u);
  PushAssembler a;
  std::vector<SensorSample> live;
  // Delivered in a shuffled order, one repeated.
  for (std::size_t i : {1, 0, 2, 2, 4, 3, 5, 7, 6}) {
    a.add(parse_sensorlogger_push(messages[i]));
    const auto ready = a.take_ready();
    live.insert(live.end(), ready.begin(), ready.end());
  }
  const auto rest = a.take_rest();
  live.insert(live.end(), rest.begin(), rest.end());
  EXPECT_TRUE(time_ordered(live));
  EXPECT_EQ(live.size(), sim.accelerometer.size() + sim.gyroscope.size() + sim.magnetometer.size() +
                             sim.barometer.size() + sim.gnss.size());
  const traverse::engine::Session s = a.build();
  ASSERT_EQ(s.accelerometer.size(), sim.accelerometer.size());
  for (std::size_t i = 0; i < s.accelerometer.size(); ++i)
    ASSERT_EQ(s.accelerometer.y[i], sim.accelerometer.y[i]);
  EXPECT_EQ(s.gnss.size(), sim.gnss.size());
  ASSERT_EQ(s.gnss.size(), 4u);
  EXPECT_TRUE(std::isnan(s.gnss.h_acc_m[2]));
  EXPECT_EQ(s.gnss.h_acc_m[3], 5.5);
  EXPECT_EQ(a.duplicates(), 1u);
}

TEST(SensorLoggerPush, EveryTruncationIsAParseError) {
  const std::string body = message(3);
  for (std::size_t n = 0; n + 1 < body.size(); ++n) {
    try {
      parse_sensorlogger_push(std::string_view(body).substr(0, n));
      ADD_FAILURE() << "cut at " << n << " parsed";
    } catch (const ParseError&) {
    }
  }
}
