#pragma once
// Sensor Logger (the iOS/Android app by Kelvin Choi), formats.md §3: the zip export of CSV
// files, the JSON export, and — for the simulator and the tests — writers of both. The HTTP
// Push messages are in sensorlogger_push.hpp.
//
// Every reader maps the same way: `time` (UTC epoch ns, read as an integer) becomes seconds
// since t0 = the earliest sample of the streams used; acceleration with gravity comes from
// TotalAcceleration, else Accelerometer + Gravity matched by time; iOS acceleration is turned
// into Android's sign convention unless Metadata says "Standardise Units & Frames" was on;
// negative Location accuracies are invalid (NaN). What is not used is listed in a note.
#include <string>
#include <string_view>
#include <vector>

#include "api/parse_error.hpp"
#include "api/parsed_session.hpp"
#include "api/zip_reader.hpp"

namespace traverse::api {

inline constexpr std::string_view kSensorLoggerZipFormat = "sensorlogger-zip";
inline constexpr std::string_view kSensorLoggerJsonFormat = "sensorlogger-json";
inline constexpr std::string_view kSensorLoggerPushFormat = "sensorlogger-push";

struct SensorLoggerFile {
  std::string name;  // path inside the export, '/'-separated: "walk/Accelerometer.csv"
  std::string contents;
};

// A zip export: the CSVs at the archive's root or inside one folder. Throws ParseError (a
// corrupt or truncated archive, entries sharing bytes, a malformed line naming file, line and
// column, no accelerometer, the sensor files inflating past `budget`). Only the sensor files
// and Metadata.csv are inflated; other files are noted with their size.
ParsedSession parse_sensorlogger_zip(std::string_view bytes, const InflateBudget& budget = {});

// The same from files already extracted (a folder on disk): names as in the archive.
ParsedSession parse_sensorlogger_files(const std::vector<SensorLoggerFile>& files,
                                       std::string_view format = kSensorLoggerZipFormat);

// The JSON export: one array of {"sensor": "Accelerometer", "time": "<ns>", "x": "…", …}
// records, values as strings or numbers. Throws ParseError naming line, record index and field.
ParsedSession parse_sensorlogger_json(std::string_view bytes);

// An Android-style export of a session (for the simulator and tests): in one top-level folder
// "<folder>/", Accelerometer.csv (without gravity) + Gravity.csv, or TotalAcceleration.csv when
// `with_total_acceleration`; Gyroscope, Magnetometer, Barometer and Location when the session
// has them; Metadata.csv (platform android). Gravity is estimated from the accelerometer by a
// low-pass filter (see sensorlogger_write.cpp); Accelerometer.csv = total − gravity at the same
// times, so reading the zip back gives the total within rounding. `time` = t0_unix + t in ns
// (t0_unix, else 2026-01-01T00:00:00Z). Throws std::invalid_argument for an empty accelerometer.
std::string write_sensorlogger_zip(const engine::Session& s, bool with_total_acceleration,
                                   std::string_view folder = "recording");

// The JSON export of the same records (TotalAcceleration, Gyroscope, …, values as strings).
std::string write_sensorlogger_json(const engine::Session& s);

}  // namespace traverse::api
