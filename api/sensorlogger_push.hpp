#pragma once
// Sensor Logger's HTTP Push (formats.md §3): during a recording the app POSTs, once per
// batching period,
//   {"messageId": 7, "sessionId": "…", "deviceId": "…",
//    "payload": [{"name": "accelerometer", "time": 1698501144401773000,
//                 "values": {"x": …, "y": …, "z": …}, "accuracy": 3}, …]}
// Delivery is at most once: messages may be lost, repeated or arrive out of order. A
// PushAssembler collects one session's messages, de-duplicated by messageId, and gives either
// the whole Session (build) or, live, the samples in time order as soon as they are safe to
// release (take_ready).
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "api/parse_error.hpp"
#include "api/parsed_session.hpp"

namespace traverse::engine {
class Engine;
}

namespace traverse::api {

// One reading, as sent. Which fields hold values depends on `name`: x, y, z for accelerometer,
// totalacceleration, gravity, gyroscope, magnetometer (and their *uncalibrated variants);
// pressure_hpa for barometer; the location fields for location. The others are NaN.
struct PushSample {
  std::string name;  // lower-case as sent: "accelerometer", "location", …
  std::int64_t time_ns = 0;
  double x = engine::kNaN, y = engine::kNaN, z = engine::kNaN;
  double pressure_hpa = engine::kNaN;
  double latitude = engine::kNaN, longitude = engine::kNaN, altitude = engine::kNaN;
  double horizontal_accuracy = engine::kNaN, vertical_accuracy = engine::kNaN, speed = engine::kNaN,
         bearing = engine::kNaN;
};

struct PushMessage {
  std::int64_t message_id = 0;
  std::string session_id, device_id;
  std::vector<PushSample> payload;            // the sensors the engine can use
  std::map<std::string, std::size_t> unused;  // other sensors: name → readings
};

// Parses one message body. Throws ParseError naming the member and what was expected:
// "messageId: expected an integer, found none", "payload[3].values.x: expected a number, …".
// Values may be numbers or numeric strings; `values` may also be flattened into the reading.
PushMessage parse_sensorlogger_push(std::string_view body);

// A sample ready for the engine, in the Session's conventions: accelerometer with gravity
// (m/s², Android signs), gyroscope rad/s, magnetometer µT, barometer hPa, gnss degrees/m.
struct SensorSample {
  enum class Kind { accelerometer, gyroscope, magnetometer, barometer, gnss };
  Kind kind = Kind::accelerometer;
  std::int64_t time_ns = 0;
  double t = 0;  // seconds since the assembler's t0_ns()
  double x = engine::kNaN, y = engine::kNaN,
         z = engine::kNaN;             // accelerometer, gyroscope, magnetometer
  double pressure_hpa = engine::kNaN;  // barometer
  double lat = engine::kNaN, lon = engine::kNaN, alt = engine::kNaN, h_acc_m = engine::kNaN,
         v_acc_m = engine::kNaN, speed_mps = engine::kNaN,
         course_deg = engine::kNaN;  // gnss; negative accuracies, speeds, bearings → NaN
};

// Pushes one sample into the incremental engine on its stream, as a live session does.
void push_to(engine::Engine& engine, const SensorSample& s);

struct PushAssemblerOptions {
  // A missing messageId is given up as lost once more than this many later messages have
  // arrived; until then the later ones wait, so samples are never released out of order.
  std::size_t max_wait_messages = 3;
  std::int64_t first_message_id = 0;  // the app counts from 0
  // Push carries no platform: an iPhone without "Standardise Units & Frames" sends
  // acceleration with the opposite sign (sensorlogger_records.cpp), which this undoes.
  bool ios_frames = false;
};

class PushAssembler {
 public:
  explicit PushAssembler(PushAssemblerOptions options = {});

  // Adds a message. False when its messageId was added before (the repeat is ignored). Throws
  // ParseError when it belongs to another session than the first message added.
  bool add(PushMessage message);

  // Every message so far as one Session: all samples merged by time, repeats of (name, time)
  // dropped, t0 = the earliest sample, the same mapping as the exports (formats.md §3).
  // Throws ParseError when there is no accelerometer.
  engine::Session build() const;
  // What build() noticed (lost messages, unused sensors, …), as ParsedSession notes.
  std::vector<std::string> notes() const;

  // Live: the samples that can be released now, in time order. A message is released when
  // every earlier messageId has been released or given up (see PushAssemblerOptions); all its
  // samples are released at once, merged by time with the other released messages. A sample
  // older than one already released (it came in a late message, or a message given up for
  // lost arrived after all) is dropped and counted, never released out of order.
  // t = (time_ns − t0_ns()) s, t0 = the earliest sample of the first release.
  // Accelerometer (without gravity) gets the gravity reading of the same time, else the
  // nearest released one; totalacceleration, once seen, is used instead of both.
  std::vector<SensorSample> take_ready();
  // End of the session: gives up every gap and releases what is held.
  std::vector<SensorSample> take_rest();

  std::int64_t t0_ns() const { return t0_ns_; }  // 0 until the first release
  std::size_t messages() const { return by_id_.size(); }
  std::size_t duplicates() const { return duplicates_; }
  std::size_t lost_messages() const { return lost_count_; }   // ids given up (some may come later)
  std::size_t late_samples() const { return late_samples_; }  // dropped: older than released
  std::size_t unmatched_samples() const { return unmatched_samples_; }  // accelerometer, no gravity

 private:
  std::vector<SensorSample> release(bool everything);
  std::vector<const PushMessage*> next_messages(bool everything);
  bool admit(const PushSample& p);
  bool to_sensor_sample(const std::vector<const PushSample*>& samples, std::size_t i,
                        SensorSample& s);
  ParsedSession assemble_all() const;

  PushAssemblerOptions options_;
  std::map<std::int64_t, PushMessage> by_id_;  // every message, for build()
  std::set<std::int64_t> waiting_;             // added, not yet released
  std::int64_t next_id_;
  std::size_t duplicates_ = 0, late_samples_ = 0, unmatched_samples_ = 0, lost_count_ = 0;
  std::map<std::string, std::pair<bool, std::int64_t>> last_time_;  // per name: released, when
  std::string session_id_, device_id_;
  std::int64_t t0_ns_ = 0, last_released_ns_ = 0;
  bool released_any_ = false, total_seen_ = false;
  bool have_gravity_ = false;
  double gravity_[3] = {0, 0, 0};
};

// A session as the app would push it: messageId from 0, one message per `batch_s` seconds of
// samples (totalacceleration, gyroscope, magnetometer, barometer, location), times in ns from
// t0_unix (else 2026-01-01T00:00:00Z). For the server's replay tests.
std::vector<std::string> write_sensorlogger_push(const engine::Session& s,
                                                 const std::string& session_id,
                                                 const std::string& device_id, double batch_s);

}  // namespace traverse::api
