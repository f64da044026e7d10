#pragma once
// Internal to the Sensor Logger readers (CSV, JSON export, HTTP Push): the recording as the app
// wrote it — one raw series per sensor, integer nanosecond times, values in the app's columns —
// and the one function that turns it into a Session, so that every way in maps the same way.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "api/parsed_session.hpp"

namespace traverse::api::sensorlogger {

enum class Stream : int {
  accelerometer,       // without gravity (Accelerometer.csv)
  total_acceleration,  // with gravity (TotalAcceleration.csv, Android)
  gravity,
  accelerometer_uncalibrated,  // with gravity; g on iOS unless standardised
  gyroscope,
  magnetometer,
  magnetometer_uncalibrated,
  barometer,
  location,
};
inline constexpr std::size_t kStreams = 9;

struct Column {
  std::string_view name;
  bool required;
};

struct StreamInfo {
  Stream stream;
  std::string_view file;  // "Accelerometer": the CSV's base name and the JSON export's "sensor"
  std::string_view push;  // "accelerometer": the HTTP Push name
  std::span<const Column> columns;
};

const StreamInfo& info(Stream s);
// Case-insensitive look-ups; nullptr for a sensor the engine does not use.
const StreamInfo* stream_for_file(std::string_view base_name);
const StreamInfo* stream_for_push(std::string_view name);

struct RawSeries {
  std::vector<std::int64_t> time;  // UTC epoch nanoseconds
  std::vector<double> values;      // columns.size() per record, in the StreamInfo's order
  std::string source;              // where it came from, for notes: "walk/Gyroscope.csv"
};

struct Recording {
  std::array<RawSeries, kStreams> streams;
  std::string platform;              // "ios", "android", or empty when unknown
  std::optional<bool> standardised;  // "Standardise Units & Frames", when Metadata says
  std::string device_model, device_id, session_id;
  std::map<std::string, std::string> unused;  // what was not read → "(1742 rows)" or ""
  std::vector<std::string> notes;

  RawSeries& operator[](Stream s) { return streams[static_cast<std::size_t>(s)]; }
  const RawSeries& operator[](Stream s) const { return streams[static_cast<std::size_t>(s)]; }
};

// A field without its blanks: spaces and tabs, and at its end also the '\r' of a CRLF line.
std::string_view trim_field(std::string_view field);
// Text → number the way every reader needs it: surrounding blanks allowed, nothing else.
bool parse_number(std::string_view text, double& out);
// A JSON number's raw token as simdjson gives it (it may carry trailing whitespace).
std::string_view number_token_text(std::string_view raw_token);
// An integer count of nanoseconds; "123.0" (a float-formatted integer) is accepted too.
bool parse_time_ns(std::string_view text, std::int64_t& out);
// What is wrong with one record's values (latitude out of range, …), or empty; `column` is set
// to the offending column's index.
std::string check_record(Stream s, std::span<const double> values, std::size_t& column);
// Reads Metadata's fields (lower-cased names: platform, device name, device id, standardisation).
void apply_metadata(std::span<const std::string_view> names,
                    std::span<const std::string_view> values, Recording& rec);

// The Session: sorted and de-duplicated streams, t0 = the earliest time, acceleration with
// gravity, iOS frames turned into Android's, invalid GNSS accuracies as NaN — each with a note.
// Throws ParseError when there is no usable accelerometer.
ParsedSession assemble(Recording rec, std::string_view format);

}  // namespace traverse::api::sensorlogger
