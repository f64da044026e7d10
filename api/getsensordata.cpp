// GetSensorData logs are read line by line with memchr and std::from_chars: no streams, no
// per-line allocation.
#include "api/getsensordata.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/ascii.hpp"
#include "base/utc_time.hpp"

namespace traverse::api {
namespace {

// Field names as the app's header documents them (field 0 is the record type).
constexpr std::string_view kAcce[] = {"ACCE",  "AppTimestamp", "SensorTimestamp", "Acc_X",
                                      "Acc_Y", "Acc_Z",        "Accuracy"};
constexpr std::string_view kGyro[] = {"GYRO",  "AppTimestamp", "SensorTimestamp", "Gyr_X",
                                      "Gyr_Y", "Gyr_Z",        "Accuracy"};
constexpr std::string_view kMagn[] = {"MAGN",  "AppTimestamp", "SensorTimestamp", "Mag_X",
                                      "Mag_Y", "Mag_Z",        "Accuracy"};
constexpr std::string_view kPres[] = {"PRES", "AppTimestamp", "SensorTimestamp", "Pres",
                                      "Accuracy"};
constexpr std::string_view kGnss[] = {"GNSS",  "AppTimestamp", "UTC_s",   "Latit",
                                      "Long",  "Altitude",     "Bearing", "Accuracy",
                                      "Speed", "SatInView",    "SatInUse"};
constexpr std::string_view kPosi[] = {"POSI",      "Timestamp", "Counter",    "Latitude",
                                      "Longitude", "floor ID",  "Building ID"};

constexpr std::string_view kLatitude = "a latitude in degrees between -90 and 90";
constexpr std::string_view kLongitude = "a longitude in degrees between -180 and 180";

// The fields of one record, split on ';' on demand.
class Record {
 public:
  Record(std::string_view line, std::size_t line_no, std::size_t offset,
         std::span<const std::string_view> names)
      : line_(line), line_no_(line_no), offset_(offset), names_(names) {}

  // Field i's text; fields must be asked for in increasing order.
  std::string_view field(int i, int last_needed) {
    while (index_ < i) {
      if (pos_ > line_.size()) missing(last_needed);
      const std::size_t semi = line_.find(';', pos_);
      pos_ = semi == std::string_view::npos ? line_.size() + 1 : semi + 1;
      ++index_;
    }
    if (pos_ > line_.size()) missing(last_needed);
    std::size_t semi = line_.find(';', pos_);
    if (semi == std::string_view::npos) semi = line_.size();
    return line_.substr(pos_, semi - pos_);
  }

  double number(int i, int last_needed) {
    const std::string_view text = field(i, last_needed);
    double d;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), d);
    if (r.ec == std::errc() && r.ptr == text.data() + text.size() && !text.empty()) [[likely]]
      return d;
    return slow_number(text, i);
  }

  // Empty → NaN: the app leaves fields it has no value for empty.
  double optional_number(int i, int last_needed) {
    const std::string_view text = field(i, last_needed);
    if (text.empty()) return engine::kNaN;
    return number(i, last_needed);
  }

  // Field i as a number within [lo, hi]; `expected` says what it is.
  double bounded(int i, int last_needed, double lo, double hi, std::string_view expected) {
    const std::string_view text = field(i, last_needed);
    const double d = number(i, last_needed);
    if (d < lo || d > hi)
      fail(i, "expected " + std::string(expected) + ", found " +
                  quote_excerpt(base::trim(text, base::kLineSpace)));
    return d;
  }

  // Field i as an integer (surrounding blanks allowed), or nullopt; its text in `text`.
  std::optional<int> integer(int i, int last_needed, std::string_view& text) {
    text = base::trim(field(i, last_needed), base::kLineSpace);
    int n = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), n);
    if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
      return std::nullopt;
    return n;
  }

  [[noreturn]] void fail(int i, const std::string& detail) const {
    ParseLocation where;
    where.line = line_no_;
    where.record = std::string(names_[0]);
    where.field = "field " + std::to_string(i) + " (" +
                  std::string(names_[static_cast<std::size_t>(i)]) + ")";
    where.byte_offset = offset_ + std::min(pos_, line_.size());
    throw ParseError(std::move(where), detail);
  }

 private:
  std::string_view line_;
  std::size_t line_no_, offset_;
  std::span<const std::string_view> names_;
  std::size_t pos_ = 0;  // start of field index_
  int index_ = 0;

  // Surrounding blanks are tolerated; anything else is an error naming the text.
  double slow_number(std::string_view text, int i) const {
    std::string_view t = base::trim(text, base::kSpaceTab);
    if (!t.empty() && t.front() == '+') t.remove_prefix(1);
    double d;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), d);
    if (!t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size()) return d;
    if (text.empty()) fail(i, "expected a number, found an empty field");
    if (r.ec == std::errc::result_out_of_range)
      fail(i, "expected a number, found " + quote_excerpt(text) + " (out of double range)");
    fail(i, "expected a number, found " + quote_excerpt(text));
  }

  [[noreturn]] void missing(int last_needed) const {
    ParseLocation where;
    where.line = line_no_;
    where.record = std::string(names_[0]);
    where.byte_offset = offset_;
    const auto found = std::count(line_.begin(), line_.end(), ';') + 1;
    throw ParseError(std::move(where),
                     "expected at least " + std::to_string(last_needed + 1) + " fields (up to " +
                         std::string(names_[static_cast<std::size_t>(last_needed)]) + "), found " +
                         std::to_string(found));
  }
};

// "Wed Jun 14 10:00:58 GMT+02:00 2023" (Java's Date.toString) → UTC seconds; the zone must be
// GMT/UTC with an optional ±hh:mm offset.
std::optional<double> creation_date(std::string_view text, std::string& why) {
  std::vector<std::string_view> parts;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t start = text.find_first_not_of(" \t", pos);
    if (start == std::string_view::npos) break;
    const std::size_t end = std::min(text.find_first_of(" \t", start), text.size());
    parts.push_back(text.substr(start, end - start));
    pos = end;
  }
  if (parts.size() != 6) {
    why = "expected \"Wed Jun 14 10:00:58 GMT+02:00 2023\", found " + quote_excerpt(text, 60);
    return std::nullopt;
  }
  static constexpr std::string_view kMonths[] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                                 "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
  const auto month = std::find(std::begin(kMonths), std::end(kMonths), parts[1]) - kMonths + 1;
  int day = 0, year = 0, h = 0, m = 0, s = 0;
  std::from_chars(parts[2].data(), parts[2].data() + parts[2].size(), day);
  std::from_chars(parts[5].data(), parts[5].data() + parts[5].size(), year);
  const std::string_view clock = parts[3];
  const bool clock_ok = clock.size() == 8 && clock[2] == ':' && clock[5] == ':' &&
                        std::from_chars(clock.data(), clock.data() + 2, h).ec == std::errc() &&
                        std::from_chars(clock.data() + 3, clock.data() + 5, m).ec == std::errc() &&
                        std::from_chars(clock.data() + 6, clock.data() + 8, s).ec == std::errc();
  std::string_view zone = parts[4];
  if (zone.starts_with("GMT") || zone.starts_with("UTC"))
    zone.remove_prefix(3);
  else {
    why = "the time zone " + quote_excerpt(parts[4]) + " is not GMT or UTC";
    return std::nullopt;
  }
  if (month > 12 || day < 1 || day > 31 || year < 1970 || !clock_ok) {
    why = "expected \"Wed Jun 14 10:00:58 GMT+02:00 2023\", found " + quote_excerpt(text, 60);
    return std::nullopt;
  }
  char iso[48];
  std::snprintf(iso, sizeof iso, "%04d-%02d-%02dT%02d:%02d:%02d%.*s", year, static_cast<int>(month),
                day, h, m, s, static_cast<int>(zone.size()), zone.data());
  std::string text_iso = iso;
  if (zone.empty()) text_iso += 'Z';
  try {
    return base::parse_iso8601_utc(text_iso);
  } catch (const std::invalid_argument& e) {
    why = std::string(e.what()) + " in " + quote_excerpt(text, 60);
    return std::nullopt;
  }
}

bool is_tag(std::string_view tag) {
  if (tag.empty() || tag.size() > 8) return false;
  for (char c : tag)
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'))) return false;
  return true;
}

// Every field is read before anything is stored, so a record that fails leaves no trace.
void read_vec3(Record& r, engine::Vec3Series& s) {
  const double t = r.number(1, 5), x = r.number(3, 5), y = r.number(4, 5), z = r.number(5, 5);
  s.t.push_back(t);
  s.x.push_back(x);
  s.y.push_back(y);
  s.z.push_back(z);
}

void read_pressure(Record& r, engine::PressureSeries& b) {
  const double t = r.number(1, 3), hpa = r.number(3, 3);
  b.t.push_back(t);
  b.pressure_hpa.push_back(hpa);
}

// A POSI record: a landmark the walker marked, at a known floor.
engine::ControlPoint read_landmark(Record& r) {
  engine::ControlPoint cp;
  cp.t = r.number(1, 5);
  std::string_view counter, floor;
  if (!r.integer(2, 5, counter))
    r.fail(2, "expected an integer landmark counter, found " + quote_excerpt(counter));
  cp.lat = r.bounded(3, 5, -90, 90, kLatitude);
  cp.lon = r.bounded(4, 5, -180, 180, kLongitude);
  const std::optional<int> f = r.integer(5, 5, floor);
  if (!f || *f < engine::kLowestFloor || *f > engine::kHighestFloor)
    r.fail(5, "expected an integer floor between " + std::to_string(engine::kLowestFloor) +
                  " and " + std::to_string(engine::kHighestFloor) + ", found " +
                  quote_excerpt(floor));
  cp.floor = *f;
  cp.sigma_m = 0.5;
  cp.name = "POSI " + std::string(counter);
  return cp;
}

// The log read line by line into a session, and what is said of it besides.
class LogReader {
 public:
  explicit LogReader(ParsedSession& parsed) : parsed_(parsed), s_(parsed.session) {}

  void read(std::string_view text) {
    std::size_t pos = 0, line_no = 0;
    bool unterminated = false;  // the line being read is the last and has no newline
    try {
      while (pos < text.size()) {
        ++line_no;
        const std::size_t offset = pos;
        const void* nl = std::memchr(text.data() + pos, '\n', text.size() - pos);
        const std::size_t end =
            nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - text.data()) : text.size();
        std::string_view line = text.substr(pos, end - pos);
        pos = end + 1;
        unterminated = nl == nullptr;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (line.empty()) continue;
        if (line[0] == '%')
          read_comment(line);
        else
          read_record(line, line_no, offset);
      }
    } catch (const ParseError& e) {
      // A last line with no newline, after others, is where the app stopped writing (killed,
      // battery out): that one record, cut short, is dropped and said (a record that fails
      // stores nothing, and every line before it was read). Anything earlier is an error.
      if (!unterminated || line_no == 1) throw;
      parsed_.notes.push_back(
          std::string("dropped the last line, cut short with no newline after it: ") + e.what());
    }
  }

  void say_what_was_left() {
    if (!skipped_.empty()) {
      std::string note = "skipped ";
      for (const auto& [tag, count] : skipped_)
        note += (note.size() > 8 ? ", " : "") + std::to_string(count) + " " + tag;
      parsed_.notes.push_back(note + " records (not used by the engine)");
    }
    if (repeated_fixes_ > 0)
      parsed_.notes.push_back("dropped " + std::to_string(repeated_fixes_) +
                              " repeated GNSS records (the app logs each fix twice)");
  }

  // The fix's UTC stamp ties AppTimestamp to UTC; the creation date is whole seconds of the
  // phone clock, a fallback.
  void set_t0() {
    std::string why;
    if (!s_.gnss.empty() && first_fix_utc_ > 1e8 && first_fix_utc_ < 1e10) {
      s_.t0_unix = first_fix_utc_ - first_fix_t_;
      parsed_.notes.push_back("t0 from the first GNSS fix: " +
                              base::format_iso8601_utc(*s_.t0_unix));
    } else if (!creation_.empty()) {
      s_.t0_unix = creation_date(creation_, why);
      if (s_.t0_unix)
        parsed_.notes.push_back("t0 from the header's creation date: " +
                                base::format_iso8601_utc(*s_.t0_unix));
      else
        parsed_.notes.push_back("t0 unknown: the header's creation date is not readable: " + why);
    } else {
      parsed_.notes.push_back("t0 unknown: no GNSS fix and no \"% Date of creation\" header line");
    }
  }

 private:
  ParsedSession& parsed_;
  engine::Session& s_;
  std::map<std::string, std::size_t, std::less<>> skipped_;
  std::string_view previous_fix_;  // a GNSS line after its AppTimestamp
  std::size_t repeated_fixes_ = 0;
  double first_fix_utc_ = engine::kNaN, first_fix_t_ = engine::kNaN;
  std::string_view creation_;

  void read_comment(std::string_view line) {
    const std::string_view body = base::trim(line.substr(1), base::kLineSpace);
    if (body.starts_with("Model:"))
      s_.device.model = std::string(base::trim(body.substr(6), base::kLineSpace));
    if (body.starts_with("Date of creation:"))
      creation_ = base::trim(body.substr(17), base::kLineSpace);
  }

  void read_record(std::string_view line, std::size_t line_no, std::size_t offset) {
    const std::string_view tag = line.substr(0, std::min(line.find(';'), line.size()));
    if (tag == "GYRO") {
      Record r(line, line_no, offset, kGyro);
      read_vec3(r, s_.gyroscope);
    } else if (tag == "ACCE") {
      Record r(line, line_no, offset, kAcce);
      read_vec3(r, s_.accelerometer);
    } else if (tag == "MAGN") {
      Record r(line, line_no, offset, kMagn);
      read_vec3(r, s_.magnetometer);
    } else if (tag == "PRES") {
      Record r(line, line_no, offset, kPres);
      read_pressure(r, s_.barometer);
    } else if (tag == "GNSS") {
      Record r(line, line_no, offset, kGnss);
      read_fix(r, line);
    } else if (tag == "POSI") {
      Record r(line, line_no, offset, kPosi);
      s_.control_points.push_back(read_landmark(r));
    } else if (is_tag(tag)) {
      auto it = skipped_.find(tag);
      if (it == skipped_.end()) it = skipped_.emplace(std::string(tag), 0).first;
      ++it->second;
    } else {
      ParseLocation where;
      where.line = line_no;
      where.byte_offset = offset;
      throw ParseError(std::move(where),
                       "expected a record like \"ACCE;...\" or a \"%\" comment, found " +
                           quote_excerpt(line, 32));
    }
  }

  void read_fix(Record& r, std::string_view line) {
    const double t = r.number(1, 8);
    const std::string_view app_ts = r.field(1, 8);
    const std::string_view fix =
        line.substr(static_cast<std::size_t>(app_ts.data() - line.data()) + app_ts.size());
    const double utc = r.number(2, 8);
    const double lat = r.bounded(3, 8, -90, 90, kLatitude);
    const double lon = r.bounded(4, 8, -180, 180, kLongitude);
    const double alt = r.optional_number(5, 8);
    const double bearing = r.optional_number(6, 8);
    const double accuracy = r.optional_number(7, 8);
    const double speed = r.optional_number(8, 8);
    if (fix == previous_fix_) {
      ++repeated_fixes_;
      return;
    }
    previous_fix_ = fix;
    if (s_.gnss.empty()) first_fix_utc_ = utc, first_fix_t_ = t;
    engine::GnssSeries& g = s_.gnss;
    g.t.push_back(t);
    g.lat.push_back(lat);
    g.lon.push_back(lon);
    g.alt.push_back(alt);
    g.h_acc_m.push_back(accuracy);
    g.v_acc_m.push_back(engine::kNaN);
    g.speed_mps.push_back(speed);
    g.course_deg.push_back(bearing);
  }
};

}  // namespace

ParsedSession parse_getsensordata(std::string_view text) {
  ParsedSession parsed;
  engine::Session& s = parsed.session;
  s.format = "getsensordata";
  s.gyroscope_bias_removed = true;  // GYRO is Android's calibrated gyroscope
  s.device.placement = engine::DevicePlacement::hand;
  s.device.forward_axis = "+y";

  // A typical log is ~55 bytes a record, a quarter of them accelerometer samples.
  const std::size_t guess = text.size() / 55 / 4;
  for (engine::Vec3Series* v : {&s.accelerometer, &s.gyroscope, &s.magnetometer})
    for (auto* c : {&v->t, &v->x, &v->y, &v->z}) c->reserve(guess);

  LogReader log(parsed);
  log.read(text);
  if (s.accelerometer.empty())
    throw ParseError({}, "no ACCE records: a GetSensorData log needs the accelerometer");
  log.say_what_was_left();
  log.set_t0();
  return parsed;
}

}  // namespace traverse::api
