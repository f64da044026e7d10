// Sensor Logger's conventions (github.com/tszheichoi/awesome-sensor-logger, UNITS.md,
// COORDINATES.md, CROSSPLATFORM.md), as assumed here:
//  - time: UTC epoch nanoseconds; seconds_elapsed is not used (may be negative or absent).
//  - calibrated acceleration and gravity are m/s² on both platforms; AccelerometerUncalibrated
//    is in g on iOS unless "Standardise Units & Frames" is on.
//  - axes are the same on both platforms (x right, y up the screen, z out of it), but iOS
//    reports acceleration and gravity with the opposite sign (flat on a table, gravity is −z on
//    iOS, +z on Android). The engine wants Android's convention, so iOS acceleration is negated
//    unless Metadata says the recording was standardised (then it already is Android's).
//  - gyroscope (rad/s) and magnetometer (µT) agree across platforms.
//  - Location: altitude is WGS84 ellipsoidal; a negative accuracy, speed or bearing is invalid.
#include "api/sensorlogger_records.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>

#include "api/parse_error.hpp"
#include "base/ascii.hpp"
#include "base/number.hpp"
#include "base/utc_time.hpp"
#include "engine/validation.hpp"

namespace traverse::api::sensorlogger {
namespace {

constexpr Column kVec3[] = {{"x", true}, {"y", true}, {"z", true}};
constexpr Column kPressure[] = {{"pressure", true}};
constexpr Column kLocation[] = {{"latitude", true},          {"longitude", true},
                                {"altitude", false},         {"horizontalAccuracy", false},
                                {"verticalAccuracy", false}, {"speed", false},
                                {"bearing", false}};
enum LocationColumn { kLat, kLon, kAlt, kHAcc, kVAcc, kSpeed, kBearing };

constexpr StreamInfo kInfo[kStreams] = {
    {Stream::accelerometer, "Accelerometer", "accelerometer", kVec3},
    {Stream::total_acceleration, "TotalAcceleration", "totalacceleration", kVec3},
    {Stream::gravity, "Gravity", "gravity", kVec3},
    {Stream::accelerometer_uncalibrated, "AccelerometerUncalibrated", "accelerometeruncalibrated",
     kVec3},
    {Stream::gyroscope, "Gyroscope", "gyroscope", kVec3},
    {Stream::magnetometer, "Magnetometer", "magnetometer", kVec3},
    {Stream::magnetometer_uncalibrated, "MagnetometerUncalibrated", "magnetometeruncalibrated",
     kVec3},
    {Stream::barometer, "Barometer", "barometer", kPressure},
    {Stream::location, "Location", "location", kLocation},
};

constexpr double kStandardGravity = 9.80665;  // the app's g

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", s);
  return buf;
}

// Sorts a series by time (stable) and drops records whose time repeats; says what it did.
void tidy(RawSeries& r, std::size_t width, std::vector<std::string>& notes) {
  const std::size_t n = r.time.size();
  if (n == 0) return;
  std::size_t out_of_order = 0;
  for (std::size_t i = 1; i < n; ++i) out_of_order += r.time[i] < r.time[i - 1];
  if (out_of_order > 0) {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return r.time[a] < r.time[b]; });
    std::vector<std::int64_t> time(n);
    std::vector<double> values(n * width);
    for (std::size_t i = 0; i < n; ++i) {
      time[i] = r.time[order[i]];
      std::copy_n(r.values.begin() + static_cast<std::ptrdiff_t>(order[i] * width), width,
                  values.begin() + static_cast<std::ptrdiff_t>(i * width));
    }
    r.time = std::move(time);
    r.values = std::move(values);
    notes.push_back(r.source + ": sorted by time (" + std::to_string(out_of_order) +
                    " records were out of order)");
  }
  std::size_t kept = 1;
  for (std::size_t i = 1; i < n; ++i) {
    if (r.time[i] == r.time[kept - 1]) continue;
    if (kept != i) {
      r.time[kept] = r.time[i];
      std::copy_n(r.values.begin() + static_cast<std::ptrdiff_t>(i * width), width,
                  r.values.begin() + static_cast<std::ptrdiff_t>(kept * width));
    }
    ++kept;
  }
  if (kept < n) {
    notes.push_back(r.source + ": dropped " + std::to_string(n - kept) +
                    " records repeating an earlier record's time (the first was kept)");
    r.time.resize(kept);
    r.values.resize(kept * width);
  }
}

double seconds_between(std::int64_t t, std::int64_t t0) {
  return static_cast<double>(t - t0) / 1e9;  // correctly rounded
}

void fill_vec3(engine::Vec3Series& out, const RawSeries& r, std::int64_t t0, double scale) {
  const std::size_t n = r.time.size();
  out.t.resize(n), out.x.resize(n), out.y.resize(n), out.z.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.t[i] = seconds_between(r.time[i], t0);
    out.x[i] = scale * r.values[3 * i];
    out.y[i] = scale * r.values[3 * i + 1];
    out.z[i] = scale * r.values[3 * i + 2];
  }
}

// Accelerometer (without gravity) + Gravity at the accelerometer's times: the same time when
// Gravity has it (iOS: both come from one device-motion update), else linear interpolation,
// else (outside Gravity's span) the nearest gravity sample.
void add_gravity(engine::Vec3Series& acc, const RawSeries& acc_raw, const RawSeries& g, double sign,
                 std::vector<std::string>& notes) {
  constexpr std::int64_t kHoldWarnNs = 50'000'000;
  std::size_t j = 0, held = 0;
  const std::size_t m = g.time.size();
  for (std::size_t i = 0; i < acc.size(); ++i) {
    const std::int64_t t = acc_raw.time[i];
    while (j < m && g.time[j] < t) ++j;
    double gv[3];
    if (j < m && g.time[j] == t) {
      for (int k = 0; k < 3; ++k) gv[k] = g.values[3 * j + static_cast<std::size_t>(k)];
    } else if (j == 0 || j == m) {
      const std::size_t near = j == 0 ? 0 : m - 1;
      for (int k = 0; k < 3; ++k) gv[k] = g.values[3 * near + static_cast<std::size_t>(k)];
      held += std::llabs(g.time[near] - t) > kHoldWarnNs;
    } else {
      const double w =
          static_cast<double>(t - g.time[j - 1]) / static_cast<double>(g.time[j] - g.time[j - 1]);
      for (int k = 0; k < 3; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        gv[k] =
            g.values[3 * (j - 1) + ku] + w * (g.values[3 * j + ku] - g.values[3 * (j - 1) + ku]);
      }
    }
    acc.x[i] += sign * gv[0];
    acc.y[i] += sign * gv[1];
    acc.z[i] += sign * gv[2];
  }
  if (held > 0)
    notes.push_back(std::to_string(held) + " accelerometer samples lie more than 50 ms outside " +
                    g.source + "'s time span: the nearest gravity sample was added to them");
}

}  // namespace

const StreamInfo& info(Stream s) {
  return kInfo[static_cast<std::size_t>(s)];
}

const StreamInfo* stream_for_file(std::string_view stem) {
  for (const auto& i : kInfo)
    if (base::iequals(i.file, stem)) return &i;
  return nullptr;
}

const StreamInfo* stream_for_push(std::string_view name) {
  for (const auto& i : kInfo)
    if (base::iequals(i.push, name)) return &i;
  return nullptr;
}

std::string_view trim_field(std::string_view field) {
  return base::trim_back(base::trim_front(field, base::kSpaceTab), base::kLineSpace);
}

std::string_view number_token_text(std::string_view raw_token) {
  return base::trim_back(raw_token, base::kCSpace);
}

bool parse_number(std::string_view text, double& out) {
  std::string_view t = trim_field(text);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto v = base::parse_double(t);
  if (v) out = *v;
  return v.has_value();
}

bool parse_time_ns(std::string_view text, std::int64_t& out) {
  std::string_view t = trim_field(text);
  if (const auto dot = t.find('.'); dot != std::string_view::npos) {
    // "1610458369552987400.0": an integer a spreadsheet wrote as a float.
    if (t.find_first_not_of('0', dot + 1) != std::string_view::npos) return false;
    t = t.substr(0, dot);
  }
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  // Before 1970 is no recording's time; and two times ≥ 0 subtract without overflow.
  return r.ec == std::errc() && r.ptr == t.data() + t.size() && out >= 0;
}

std::string check_record(Stream s, std::span<const double> v, std::size_t& column) {
  if (s != Stream::location) return {};
  if (!(v[kLat] >= -90 && v[kLat] <= 90)) {
    column = kLat;
    return "expected a latitude in degrees between -90 and 90";
  }
  if (!(v[kLon] >= -180 && v[kLon] <= 180)) {
    column = kLon;
    return "expected a longitude in degrees between -180 and 180";
  }
  if (!std::isnan(v[kAlt]) &&
      !(v[kAlt] >= engine::kLowestAltitudeM && v[kAlt] <= engine::kHighestAltitudeM)) {
    column = kAlt;
    return "expected an altitude in metres between " +
           std::to_string(static_cast<int>(engine::kLowestAltitudeM)) + " and " +
           std::to_string(static_cast<int>(engine::kHighestAltitudeM));
  }
  return {};
}

void apply_metadata(std::span<const std::string_view> names,
                    std::span<const std::string_view> values, Recording& rec) {
  for (std::size_t i = 0; i < names.size() && i < values.size(); ++i) {
    const std::string key = base::lower(trim_field(names[i]));
    const std::string_view value = trim_field(values[i]);
    if (key == "platform") {
      rec.platform = base::lower(value);
    } else if (key == "device name" || key == "devicename" || key == "model") {
      rec.device_model = std::string(value);
    } else if (key == "device id" || key == "deviceid") {
      rec.device_id = std::string(value);
    } else if (key.find("standardis") != std::string::npos ||
               key.find("standardiz") != std::string::npos) {
      const std::string v = base::lower(value);
      if (v == "true" || v == "1" || v == "yes" || v == "on") rec.standardised = true;
      if (v == "false" || v == "0" || v == "no" || v == "off") rec.standardised = false;
    }
  }
}

namespace {

bool has(const Recording& rec, Stream s) {
  return !rec[s].time.empty();
}

// Leaves a stream out, saying why in rec.unused when it had records.
void skip(Recording& rec, Stream s, const std::string& why) {
  if (has(rec, s))
    rec.unused[rec[s].source] = "(" + std::to_string(rec[s].time.size()) + " records, " + why + ")";
  rec[s].time.clear();
  rec[s].values.clear();
}

// Which streams give acceleration with gravity (the first is the accelerometer's clock); the
// others are left out. Throws when none does.
std::vector<Stream> choose_acceleration(Recording& rec) {
  if (has(rec, Stream::total_acceleration)) {
    skip(rec, Stream::accelerometer, "TotalAcceleration used");
    skip(rec, Stream::gravity, "TotalAcceleration used");
    skip(rec, Stream::accelerometer_uncalibrated, "TotalAcceleration used");
    return {Stream::total_acceleration};
  }
  if (has(rec, Stream::accelerometer) && has(rec, Stream::gravity)) {
    skip(rec, Stream::accelerometer_uncalibrated, "Accelerometer + Gravity used");
    return {Stream::accelerometer, Stream::gravity};
  }
  if (has(rec, Stream::accelerometer_uncalibrated)) {
    skip(rec, Stream::accelerometer, "AccelerometerUncalibrated used: it includes gravity");
    skip(rec, Stream::gravity, "AccelerometerUncalibrated used: it includes gravity");
    return {Stream::accelerometer_uncalibrated};
  }
  if (has(rec, Stream::accelerometer))
    throw ParseError({}, rec[Stream::accelerometer].source +
                             " is acceleration without gravity: expected Gravity or "
                             "TotalAcceleration beside it, found neither");
  std::string found;
  for (std::size_t k = 0; k < kStreams; ++k)
    if (!rec.streams[k].time.empty()) found += (found.empty() ? "" : ", ") + rec.streams[k].source;
  for (const auto& [name, what] : rec.unused) found += (found.empty() ? "" : ", ") + name;
  throw ParseError({},
                   "no accelerometer: expected Accelerometer with Gravity, or "
                   "TotalAcceleration, with at least one record; found " +
                       (found.empty() ? std::string("nothing") : found));
}

// iOS acceleration and gravity point the other way (see the top of this file): the sign that
// brings them into Android's convention, said in a note.
double acceleration_sign(const Recording& rec, std::vector<std::string>& notes) {
  const bool ios = rec.platform == "ios";
  const bool flip = ios && !rec.standardised.value_or(false);
  if (rec.platform.empty())
    notes.push_back("platform unknown (no Metadata): Android's axis conventions assumed");
  else if (flip)
    notes.push_back("platform iOS without \"Standardise Units & Frames\"" +
                    std::string(rec.standardised ? "" : " (as far as Metadata tells)") +
                    ": acceleration and gravity negated into Android's convention");
  else if (ios)
    notes.push_back(
        "platform iOS with \"Standardise Units & Frames\": Android's conventions already");
  return flip ? -1.0 : 1.0;
}

void fill_barometer(engine::PressureSeries& out, const RawSeries& b, std::int64_t t0) {
  out.t.reserve(b.time.size());
  for (std::size_t i = 0; i < b.time.size(); ++i) {
    out.t.push_back(seconds_between(b.time[i], t0));
    out.pressure_hpa.push_back(b.values[i]);
  }
}

// Location records as fixes: the app's placeholder before a first fix is dropped, negative
// (invalid) accuracies, speeds and bearings become NaN; each is said in a note.
void fill_gnss(engine::GnssSeries& g, const RawSeries& l, std::int64_t t0,
               std::vector<std::string>& notes) {
  std::size_t bad_h = 0, bad_v = 0, bad_speed = 0, bad_bearing = 0, null_island = 0;
  auto valid = [](double v, std::size_t& bad) {
    if (std::isnan(v)) return engine::kNaN;
    if (v < 0) return ++bad, engine::kNaN;
    return v;
  };
  for (std::size_t i = 0; i < l.time.size(); ++i) {
    const double* v = &l.values[i * std::size(kLocation)];
    if (v[kLat] == 0 && v[kLon] == 0) {  // the app's placeholder before a first fix
      ++null_island;
      continue;
    }
    g.t.push_back(seconds_between(l.time[i], t0));
    g.lat.push_back(v[kLat]);
    g.lon.push_back(v[kLon]);
    g.alt.push_back(v[kAlt]);
    g.h_acc_m.push_back(valid(v[kHAcc], bad_h));
    g.v_acc_m.push_back(valid(v[kVAcc], bad_v));
    g.speed_mps.push_back(valid(v[kSpeed], bad_speed));
    g.course_deg.push_back(valid(v[kBearing], bad_bearing));
  }
  if (null_island > 0)
    notes.push_back(l.source + ": dropped " + std::to_string(null_island) +
                    " fixes at exactly 0°, 0° (no position yet)");
  if (bad_h > 0)
    notes.push_back(l.source + ": " + std::to_string(bad_h) +
                    " fixes with a negative horizontalAccuracy (invalid): accuracy unknown (NaN)");
  std::string invalid;
  if (bad_v > 0) invalid += std::to_string(bad_v) + " verticalAccuracy";
  if (bad_speed > 0)
    invalid += (invalid.empty() ? "" : ", ") + std::to_string(bad_speed) + " speed";
  if (bad_bearing > 0)
    invalid += (invalid.empty() ? "" : ", ") + std::to_string(bad_bearing) + " bearing";
  if (!invalid.empty())
    notes.push_back(l.source + ": negative (invalid) values set to NaN: " + invalid);
}

// A stream recorded on another clock than the accelerometer shows as a disjoint time span.
void check_clock(const engine::Vec3Series& acc, const std::vector<double>& t,
                 const std::string& source, std::vector<std::string>& notes) {
  if (t.empty()) return;
  const double acc_first = acc.t.front(), acc_last = acc.t.back();
  constexpr double kMargin = 60;
  if (t.front() > acc_last + kMargin || t.back() < acc_first - kMargin)
    notes.push_back(source + ": its samples (" + seconds_text(t.front()) + " to " +
                    seconds_text(t.back()) + " s) do not overlap the accelerometer's (" +
                    seconds_text(acc_first) + " to " + seconds_text(acc_last) +
                    " s): its clock seems to differ; kept as recorded");
}

std::string unused_note(const std::map<std::string, std::string>& unused) {
  std::string note = "not used: ";
  bool first = true;
  for (const auto& [name, what] : unused) {
    note += (first ? "" : ", ") + name + (what.empty() ? "" : " " + what);
    first = false;
  }
  return note;
}

}  // namespace

ParsedSession assemble(Recording rec, std::string_view format) {
  ParsedSession parsed;
  auto& notes = parsed.notes;
  notes.insert(notes.end(), rec.notes.begin(), rec.notes.end());
  for (std::size_t k = 0; k < kStreams; ++k) tidy(rec.streams[k], kInfo[k].columns.size(), notes);

  const std::vector<Stream> acc_sources = choose_acceleration(rec);
  if (has(rec, Stream::magnetometer))
    skip(rec, Stream::magnetometer_uncalibrated, "Magnetometer used");

  // t0: the earliest time of every stream used.
  std::int64_t t0 = std::numeric_limits<std::int64_t>::max();
  for (const auto& r : rec.streams)
    if (!r.time.empty()) t0 = std::min(t0, r.time.front());

  engine::Session& s = parsed.session;
  s.format = std::string(format);
  s.gyroscope_bias_removed = true;  // "Gyroscope" is the OS's calibrated stream
  s.id = rec.session_id;
  s.t0_unix =
      static_cast<double>(t0 / 1'000'000'000) + static_cast<double>(t0 % 1'000'000'000) * 1e-9;
  s.device.id = rec.device_id;
  s.device.model = rec.device_model;
  s.device.placement = engine::DevicePlacement::hand;
  s.device.forward_axis = "+y";
  notes.push_back("t0 from the earliest sample: " + base::format_iso8601_utc(*s.t0_unix) +
                  "; placement assumed hand-held, forward +y (Sensor Logger does not record it)");

  const double sign = acceleration_sign(rec, notes);
  const Stream main = acc_sources.front();
  double scale = sign;
  if (main == Stream::accelerometer_uncalibrated && rec.platform == "ios" &&
      !rec.standardised.value_or(false))
    scale = -kStandardGravity;  // iOS raw acceleration is in g (and the iOS sign)
  fill_vec3(s.accelerometer, rec[main], t0, scale);
  if (main == Stream::accelerometer) {
    add_gravity(s.accelerometer, rec[main], rec[Stream::gravity], sign, notes);
    notes.push_back("accelerometer = " + rec[Stream::accelerometer].source + " + " +
                    rec[Stream::gravity].source + " (acceleration with gravity)");
  }

  if (has(rec, Stream::gyroscope)) fill_vec3(s.gyroscope, rec[Stream::gyroscope], t0, 1.0);
  const Stream mag =
      has(rec, Stream::magnetometer) ? Stream::magnetometer : Stream::magnetometer_uncalibrated;
  if (has(rec, mag)) fill_vec3(s.magnetometer, rec[mag], t0, 1.0);
  if (mag == Stream::magnetometer_uncalibrated && has(rec, mag))
    notes.push_back("magnetometer from " + rec[mag].source + " (no calibrated Magnetometer)");
  if (has(rec, Stream::barometer)) fill_barometer(s.barometer, rec[Stream::barometer], t0);
  if (has(rec, Stream::location)) fill_gnss(s.gnss, rec[Stream::location], t0, notes);

  check_clock(s.accelerometer, s.gyroscope.t, rec[Stream::gyroscope].source, notes);
  check_clock(s.accelerometer, s.magnetometer.t, rec[mag].source, notes);
  check_clock(s.accelerometer, s.barometer.t, rec[Stream::barometer].source, notes);
  check_clock(s.accelerometer, s.gnss.t, rec[Stream::location].source, notes);

  if (!rec.unused.empty()) notes.push_back(unused_note(rec.unused));
  return parsed;
}

}  // namespace traverse::api::sensorlogger
