// Writes traverse-session/1. Doubles go out as the shortest text that reads back to the same
// bits (std::to_chars), written straight into the output buffer: simulator sessions are tens of
// megabytes.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "api/json_writer.hpp"
#include "api/native_session.hpp"
#include "base/utc_time.hpp"

namespace traverse::api {
namespace {

constexpr std::size_t kMaxNumber = 24;  // "-2.2250738585072014e-308"

std::string element(std::string_view path, std::size_t i) {
  return std::string(path) + "[" + std::to_string(i) + "]";
}

class Writer {
 public:
  std::string out;

  void raw(std::string_view s) { out.append(s); }

  void number(double d, std::string_view path) {
    if (!std::isfinite(d))
      throw std::invalid_argument(std::string(path) + ": " + (std::isnan(d) ? "NaN" : "infinity") +
                                  " cannot be written (JSON numbers are finite)");
    JsonWriter::append_number(out, d);
  }

  void string(std::string_view s) { JsonWriter::append_string(out, s); }

  void member(std::string_view key) {
    string(key);
    out += ':';
  }

  // ,\n"key":{ — a section of the document after its first member.
  void open_section(std::string_view key, char bracket = '{') {
    out += ",\n";
    member(key);
    out += bracket;
  }

  // ,"key":value — a member after the first of its object.
  void next_string(std::string_view key, std::string_view value) {
    out += ',';
    member(key);
    string(value);
  }
  void next_number(std::string_view key, double value, std::string_view path) {
    out += ',';
    member(key);
    number(value, path);
  }

  // "name":[v,v,…]; NaN → null when nullable (optional GNSS fields).
  void column(std::string_view name, const std::vector<double>& values, bool nullable,
              std::string_view stream) {
    member(name);
    const std::size_t start = out.size();
    out.resize(start + 2 + values.size() * (kMaxNumber + 1));
    char* p = out.data() + start;
    char* const end = out.data() + out.size();
    *p++ = '[';
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i > 0) *p++ = ',';
      const double d = values[i];
      if (std::isfinite(d)) [[likely]] {
        p = std::to_chars(p, end, d).ptr;
      } else if (nullable && std::isnan(d)) {
        p = std::copy_n("null", 4, p);
      } else {
        out.resize(start);
        number(d, element("streams." + std::string(stream) + "." + std::string(name), i));
      }
    }
    *p++ = ']';
    out.resize(static_cast<std::size_t>(p - out.data()));
  }
};

struct ColumnRef {
  std::string_view name;
  const std::vector<double>* values;
  bool optional = false;
};

bool all_nan(const std::vector<double>& v) {
  for (double d : v)
    if (!std::isnan(d)) return false;
  return true;
}

void write_stream(Writer& w, std::string_view stream, std::initializer_list<ColumnRef> columns,
                  bool& first) {
  const std::size_t n = columns.begin()->values->size();
  for (const ColumnRef& c : columns) {
    const bool absent = c.optional && (c.values->empty() || all_nan(*c.values));
    if (!absent && c.values->size() != n)
      throw std::invalid_argument("streams." + std::string(stream) + ": t has " +
                                  std::to_string(n) + " values, " + std::string(c.name) + " has " +
                                  std::to_string(c.values->size()));
  }
  w.raw(first ? "\n" : ",\n");
  first = false;
  w.member(stream);
  w.raw("{");
  bool first_column = true;
  for (const ColumnRef& c : columns) {
    if (c.optional && (c.values->empty() || all_nan(*c.values))) continue;
    w.raw(first_column ? "\n" : ",\n");
    first_column = false;
    w.column(c.name, *c.values, c.optional, stream);
  }
  w.raw("}");
}

void check_one_of(const std::string& value, std::initializer_list<std::string_view> allowed,
                  std::string_view path) {
  for (auto a : allowed)
    if (value == a) return;
  throw std::invalid_argument(std::string(path) + ": \"" + value +
                              "\" is not a value traverse-session/1 allows");
}

void write_head(Writer& w, const engine::Session& s) {
  w.raw("{");
  w.member("format");
  w.string(kNativeFormat);
  if (!s.id.empty()) {
    w.raw(",\n");
    w.member("id");
    w.string(s.id);
  }
  if (s.t0_unix) {
    w.raw(",\n");
    w.member("t0");
    w.string(base::format_iso8601_utc(*s.t0_unix));
  }
}

void write_device(Writer& w, const engine::Device& d) {
  w.open_section("device");
  w.member("id");
  w.string(d.id);
  w.next_string("model", d.model);
  w.next_string("placement", to_string(d.placement));
  w.next_string("forward_axis", d.forward_axis);
  w.raw("}");
}

void write_subject(Writer& w, const engine::Subject& subject) {
  w.open_section("subject");
  w.member("id");
  w.string(subject.id);
  if (!std::isnan(subject.height_m))
    w.next_number("height_m", subject.height_m, "subject.height_m");
  if (!std::isnan(subject.leg_length_m))
    w.next_number("leg_length_m", subject.leg_length_m, "subject.leg_length_m");
  w.raw("}");
}

void write_streams(Writer& w, const engine::Session& s) {
  w.open_section("streams");
  bool first = true;
  const auto vec3 = [&](std::string_view name, const engine::Vec3Series& v, bool required) {
    if (v.empty() && !required) return;
    write_stream(w, name, {{"t", &v.t}, {"x", &v.x}, {"y", &v.y}, {"z", &v.z}}, first);
  };
  vec3("accelerometer", s.accelerometer, true);
  vec3("gyroscope", s.gyroscope, false);
  vec3("magnetometer", s.magnetometer, false);
  if (!s.barometer.empty())
    write_stream(w, "barometer",
                 {{"t", &s.barometer.t}, {"pressure_hpa", &s.barometer.pressure_hpa}}, first);
  if (!s.gnss.empty()) {
    const engine::GnssSeries& g = s.gnss;
    write_stream(w, "gnss",
                 {{"t", &g.t},
                  {"lat", &g.lat},
                  {"lon", &g.lon},
                  {"alt", &g.alt, true},
                  {"h_acc_m", &g.h_acc_m, true},
                  {"v_acc_m", &g.v_acc_m, true},
                  {"speed_mps", &g.speed_mps, true},
                  {"course_deg", &g.course_deg, true}},
                 first);
  }
  w.raw("}");
}

void write_control_points(Writer& w, const std::vector<engine::ControlPoint>& points) {
  if (points.empty()) return;
  w.open_section("control_points", '[');
  for (std::size_t i = 0; i < points.size(); ++i) {
    const engine::ControlPoint& cp = points[i];
    const std::string path = element("control_points", i);
    w.raw(i == 0 ? "\n{" : ",\n{");
    w.member("t");
    w.number(cp.t, path + ".t");
    w.next_number("lat", cp.lat, path + ".lat");
    w.next_number("lon", cp.lon, path + ".lon");
    if (!std::isnan(cp.alt)) w.next_number("alt", cp.alt, path + ".alt");
    w.next_number("sigma_m", cp.sigma_m, path + ".sigma_m");
    if (cp.floor) {
      w.raw(",");
      w.member("floor");
      w.raw(std::to_string(*cp.floor));
    }
    if (!cp.name.empty()) w.next_string("name", cp.name);
    w.raw("}");
  }
  w.raw("]");
}

void write_calibration(Writer& w, const engine::StoredCalibration& c, bool gyroscope_bias_removed) {
  if (!c.mag_offset_ut && !c.mag_soft_iron && !c.gyro_bias_rad_s && !gyroscope_bias_removed &&
      !c.declination_deg && !c.misalignment_deg)
    return;
  w.open_section("calibration");
  bool first_member = true;
  const auto next = [&](std::string_view key) {
    if (!first_member) w.raw(",");
    first_member = false;
    w.member(key);
  };
  const auto numbers = [&](const double* v, std::size_t n, const std::string& path) {
    w.raw("[");
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) w.raw(",");
      w.number(v[i], element(path, i));
    }
    w.raw("]");
  };
  if (c.mag_offset_ut) {
    next("mag_offset_ut");
    numbers(c.mag_offset_ut->data(), 3, "calibration.mag_offset_ut");
  }
  if (c.mag_soft_iron) {
    next("mag_soft_iron");
    w.raw("[");
    for (std::size_t row = 0; row < 3; ++row) {
      if (row > 0) w.raw(",");
      numbers(c.mag_soft_iron->data() + row * 3, 3, element("calibration.mag_soft_iron", row));
    }
    w.raw("]");
  }
  if (c.gyro_bias_rad_s) {
    next("gyro_bias_rad_s");
    numbers(c.gyro_bias_rad_s->data(), 3, "calibration.gyro_bias_rad_s");
  }
  if (gyroscope_bias_removed) {  // a GetSensorData or Sensor Logger session keeps it
    next("gyro_bias_removed");
    w.raw("true");
  }
  if (c.declination_deg) {
    next("declination_deg");
    w.number(*c.declination_deg, "calibration.declination_deg");
  }
  if (c.misalignment_deg) {
    next("misalignment_deg");
    w.number(*c.misalignment_deg, "calibration.misalignment_deg");
  }
  w.raw("}");
}

}  // namespace

std::string write_native_session(const engine::Session& s) {
  check_one_of(std::string(to_string(s.device.placement)),
               {"belt", "hand", "pocket", "bag", "chest", "ear", "unknown"}, "device.placement");
  check_one_of(s.device.forward_axis, {"+x", "-x", "+y", "-y", "+z", "-z"}, "device.forward_axis");

  Writer w;
  std::size_t samples = s.barometer.size() * 2 + s.gnss.size() * 8;
  for (const engine::Vec3Series* v : {&s.accelerometer, &s.gyroscope, &s.magnetometer})
    samples += v->size() * 4;
  w.out.reserve(4096 + samples * 20);

  write_head(w, s);
  write_device(w, s.device);
  write_subject(w, s.subject);
  write_streams(w, s);
  write_control_points(w, s.control_points);
  write_calibration(w, s.calibration, s.gyroscope_bias_removed);
  w.raw("}\n");
  return std::move(w.out);
}

}  // namespace traverse::api
