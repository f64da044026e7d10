// Reads traverse-session/1 with simdjson On-Demand: sample arrays go straight into the columnar
// vectors, no object per sample. Every complaint carries the line (from the byte offset of the
// offending token) and the member path.
#include <simdjson.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <span>

#include "api/native_session.hpp"
#include "api/on_demand.hpp"
#include "api/parse_error.hpp"
#include "base/ascii.hpp"
#include "base/utc_time.hpp"
#include "engine/step_length.hpp"

namespace traverse::api {
namespace {

namespace od = simdjson::ondemand;
using simdjson::error_code;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string join(std::span<const std::string_view> names) {
  std::string out;
  for (auto n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

std::string number_text(double d) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, d);
  return std::string(buf, r.ptr);
}

// A column of a stream and what its values must be.
struct Column {
  std::string_view name;
  std::vector<double>* values;
  bool required = true;  // else absent → all NaN, and null → NaN
  double lo = -kInf, hi = kInf;
  const char* range_what = nullptr;  // "a latitude in degrees", when lo/hi restrict
  bool seen = false;
  const char* at = nullptr;
};

class Reader : OnDemandReader {
 public:
  using OnDemandReader::OnDemandReader;

  ParsedSession read();

 private:
  ParsedSession out_;
  std::set<std::string> ignored_;

  // --- errors --------------------------------------------------------------------------------

  static std::string found(od::value& v) {
    od::json_type t;
    if (v.type().get(t) != simdjson::SUCCESS) return "malformed JSON";
    const std::string_view token = base::trim_back(v.raw_json_token(), base::kCSpace);
    switch (t) {
      case od::json_type::array:
        return "an array";
      case od::json_type::object:
        return "an object";
      case od::json_type::boolean:
      case od::json_type::null:
        if (token == "true" || token == "false" || token == "null") return std::string(token);
        return "the unquoted word " + quote_excerpt(token, 40);
      case od::json_type::string:
        return "a string " + (token.size() > 40 ? std::string(token.substr(0, 37)) + "...\""
                                                : std::string(token));
      case od::json_type::number: {
        double d;
        const auto r = std::from_chars(token.data(), token.data() + token.size(), d);
        if (r.ec != std::errc() || r.ptr != token.data() + token.size())
          return "the malformed number " + quote_excerpt(token, 40);
        return "the number " + std::string(token.substr(0, 40));
      }
    }
    return "an unknown value";
  }

  [[noreturn]] void fail_value(od::value& v, std::string field, std::string_view expected,
                               error_code e) const {
    const char* at = v.raw_json_token().data();
    if (e == simdjson::INCORRECT_TYPE)
      fail(at, std::move(field), "expected " + std::string(expected) + ", found " + found(v));
    if (e == simdjson::NUMBER_ERROR || e == simdjson::NUMBER_OUT_OF_RANGE) {
      std::string_view token = v.raw_json_token();
      // Quoted and escaped: a NUL or a control byte inside the token would otherwise cut or
      // hide the very bytes that are wrong.
      fail(at, std::move(field),
           "expected " + std::string(expected) + ", found a malformed or out-of-range number " +
               quote_excerpt(token.substr(0, token.find_first_of(" \t\r\n,]}")), 40));
    }
    fail_malformed(e, std::move(field));
  }

  // --- values --------------------------------------------------------------------------------
  static std::string indexed(std::string_view path, std::size_t i) {
    return std::string(path) + "[" + std::to_string(i) + "]";
  }

  od::value value_of(simdjson::simdjson_result<od::value> r, const std::string& path) const {
    od::value v;
    if (auto e = std::move(r).get(v)) fail_malformed(e, path);
    return v;
  }

  od::object object_of(od::value& v, const std::string& path) const {
    od::object o;
    if (auto e = v.get_object().get(o)) fail_value(v, path, "an object", e);
    return o;
  }

  od::array array_of(od::value& v, const std::string& path, std::string_view expected) const {
    od::array a;
    if (auto e = v.get_array().get(a)) fail_value(v, path, expected, e);
    return a;
  }

  bool is_null(od::value& v, const std::string& path) const {
    bool null = false;
    if (auto e = v.is_null().get(null)) fail_malformed(e, path);
    return null;
  }

  std::string string_of(od::value& v, const std::string& path) const {
    std::string_view s;
    if (auto e = v.get_string().get(s)) fail_value(v, path, "a string", e);
    return std::string(s);
  }

  double number_of(od::value& v, const std::string& path, double lo = -kInf, double hi = kInf,
                   std::string_view what = "a number") const {
    const char* at = v.raw_json_token().data();
    double d;
    if (auto e = v.get_double().get(d)) fail_value(v, path, what, e);
    if (d < lo || d > hi)
      fail(at, path,
           "expected " + std::string(what) + " between " + number_text(lo) + " and " +
               number_text(hi) + ", found " + number_text(d));
    return d;
  }

  // Iterates an object's members as (key, key location, value); duplicates are errors.
  template <typename OnMember>
  void members(od::object& obj, const std::string& path, OnMember on_member) const {
    std::set<std::string, std::less<>> seen;
    for (auto result : obj) {
      od::field f;
      if (auto e = std::move(result).get(f)) fail_malformed(e, path);
      const char* key_at = f.key().raw() - 1;  // at the opening quote
      std::string_view key;
      if (auto e = f.unescaped_key().get(key)) fail_malformed(e, path);
      if (!seen.emplace(key).second)
        fail(key_at, path, "duplicate member \"" + std::string(key) + "\"");
      od::value v = f.value();
      on_member(key, key_at, v);
    }
  }

  void ignore(std::string_view path, std::string_view key) {
    ignored_.insert((path.empty() ? "" : std::string(path) + ".") + std::string(key));
  }

  // --- streams -------------------------------------------------------------------------------
  void numbers(od::array& arr, Column& c, std::string_view stream) const {
    std::vector<double>& out = *c.values;
    for (auto element : arr) {
      double d;
      if (auto e = element.get_double().get(d)) [[unlikely]] {
        fail_element(element, c, stream, out.size(), e);
      }
      if (d < c.lo || d > c.hi) [[unlikely]] {
        od::value v = element.value_unsafe();
        fail(v.raw_json_token().data(), column_path(stream, c.name, out.size()),
             "expected " + std::string(c.range_what) + " between " + number_text(c.lo) + " and " +
                 number_text(c.hi) + ", found " + number_text(d));
      }
      out.push_back(d);
    }
  }

  void numbers_or_null(od::array& arr, Column& c, std::string_view stream) const {
    std::vector<double>& out = *c.values;
    for (auto element : arr) {
      od::value v;
      if (auto e = std::move(element).get(v))
        fail_malformed(e, column_path(stream, c.name, out.size()));
      bool null = false;
      if (auto e = v.is_null().get(null))
        fail_malformed(e, column_path(stream, c.name, out.size()));
      double d = engine::kNaN;
      if (!null) {
        if (auto e = v.get_double().get(d))
          fail_value(v, column_path(stream, c.name, out.size()), "a number or null", e);
      }
      out.push_back(d);
    }
  }

  [[noreturn]] void fail_element(simdjson::simdjson_result<od::value>& element, const Column& c,
                                 std::string_view stream, std::size_t index, error_code e) const {
    od::value v;
    if (element.get(v) != simdjson::SUCCESS) fail_malformed(e, column_path(stream, c.name, index));
    fail_value(v, column_path(stream, c.name, index), "a number", e);
  }

  static std::string column_path(std::string_view stream, std::string_view column,
                                 std::size_t index) {
    return "streams." + std::string(stream) + "." + std::string(column) + "[" +
           std::to_string(index) + "]";
  }

  void read_stream(od::value& v, std::string_view stream, std::span<Column> columns) {
    const std::string path = "streams." + std::string(stream);
    const char* stream_at = v.raw_json_token().data();
    od::object obj = object_of(v, path);
    std::vector<std::string_view> names;
    for (const Column& c : columns) names.push_back(c.name);
    std::size_t longest = 0;
    members(obj, path, [&](std::string_view key, const char* key_at, od::value& field) {
      Column* c = nullptr;
      for (Column& candidate : columns)
        if (candidate.name == key) c = &candidate;
      if (c == nullptr)
        fail(key_at, path,
             "unknown field \"" + std::string(key) + "\" (expected " + join(names) + ")");
      c->seen = true;
      c->at = key_at;
      od::array arr = array_of(field, path + "." + std::string(key), "an array of numbers");
      c->values->reserve(longest);  // the columns of a stream share a length
      if (c->required)
        numbers(arr, *c, stream);
      else
        numbers_or_null(arr, *c, stream);
      longest = std::max(longest, c->values->size());
    });
    const Column& t = columns.front();
    for (const Column& c : columns)
      if (c.required && !c.seen)
        fail(stream_at, path,
             "missing field \"" + std::string(c.name) + "\" (expected " + join(names) + ")");
    for (Column& c : columns) {
      if (!c.seen) {
        c.values->assign(t.values->size(), engine::kNaN);
      } else if (c.values->size() != t.values->size()) {
        fail(c.at, path,
             "t has " + std::to_string(t.values->size()) + " values, " + std::string(c.name) +
                 " has " + std::to_string(c.values->size()));
      }
    }
  }

  void read_vec3(od::value& v, std::string_view stream, engine::Vec3Series& s) {
    Column columns[] = {{"t", &s.t}, {"x", &s.x}, {"y", &s.y}, {"z", &s.z}};
    read_stream(v, stream, columns);
  }

  void read_streams(od::value& v) {
    static constexpr std::string_view kKnown[] = {"accelerometer", "gyroscope", "magnetometer",
                                                  "barometer", "gnss"};
    const char* at = v.raw_json_token().data();
    od::object obj = object_of(v, "streams");
    bool accelerometer = false;
    engine::Session& s = out_.session;
    members(obj, "streams", [&](std::string_view key, const char* key_at, od::value& stream) {
      if (key == "accelerometer") {
        accelerometer = true;
        read_vec3(stream, key, s.accelerometer);
      } else if (key == "gyroscope") {
        read_vec3(stream, key, s.gyroscope);
      } else if (key == "magnetometer") {
        read_vec3(stream, key, s.magnetometer);
      } else if (key == "barometer") {
        Column columns[] = {{"t", &s.barometer.t}, {"pressure_hpa", &s.barometer.pressure_hpa}};
        read_stream(stream, key, columns);
      } else if (key == "gnss") {
        engine::GnssSeries& g = s.gnss;
        Column columns[] = {{"t", &g.t},
                            {"lat", &g.lat, true, -90, 90, "a latitude in degrees"},
                            {"lon", &g.lon, true, -180, 180, "a longitude in degrees"},
                            {"alt", &g.alt, false},
                            {"h_acc_m", &g.h_acc_m, false},
                            {"v_acc_m", &g.v_acc_m, false},
                            {"speed_mps", &g.speed_mps, false},
                            {"course_deg", &g.course_deg, false}};
        read_stream(stream, key, columns);
      } else {
        fail(key_at, "streams",
             "unknown stream \"" + std::string(key) + "\" (known streams: " + join(kKnown) + ")");
      }
    });
    if (!accelerometer) fail(at, "streams", "missing the required stream \"accelerometer\"");
  }

  // --- metadata ------------------------------------------------------------------------------
  std::string one_of(od::value& v, const std::string& path,
                     std::span<const std::string_view> allowed) const {
    const char* at = v.raw_json_token().data();
    std::string s = string_of(v, path);
    for (auto a : allowed)
      if (s == a) return s;
    fail(at, path, "expected one of " + join(allowed) + ", found \"" + s + "\"");
  }

  void read_device(od::value& v) {
    static constexpr std::string_view kPlacements[] = {"belt",  "hand", "pocket", "bag",
                                                       "chest", "ear",  "unknown"};
    static constexpr std::string_view kAxes[] = {"+x", "-x", "+y", "-y", "+z", "-z"};
    od::object obj = object_of(v, "device");
    engine::Device& d = out_.session.device;
    members(obj, "device", [&](std::string_view key, const char*, od::value& m) {
      const std::string path = "device." + std::string(key);
      if (key == "id" || key == "model" || key == "placement" || key == "forward_axis") {
        if (is_null(m, path)) return;
        if (key == "id") d.id = string_of(m, path);
        if (key == "model") d.model = string_of(m, path);
        if (key == "placement")  // each of kPlacements names a placement
          d.placement = *engine::placement_from_string(one_of(m, path, kPlacements));
        if (key == "forward_axis") d.forward_axis = one_of(m, path, kAxes);
      } else {
        ignore("device", key);
      }
    });
  }

  void read_subject(od::value& v) {
    od::object obj = object_of(v, "subject");
    engine::Subject& s = out_.session.subject;
    members(obj, "subject", [&](std::string_view key, const char*, od::value& m) {
      const std::string path = "subject." + std::string(key);
      if (key == "id") {
        if (!is_null(m, path)) s.id = string_of(m, path);
      } else if (key == "height_m") {
        if (!is_null(m, path))
          s.height_m = number_of(m, path, engine::kMinHeightM, engine::kMaxHeightM,
                                 "a body height in metres");
      } else if (key == "leg_length_m") {
        if (!is_null(m, path))
          s.leg_length_m = number_of(m, path, engine::kMinLegLengthM, engine::kMaxLegLengthM,
                                     "a leg length in metres");
      } else {
        ignore("subject", key);
      }
    });
  }

  void read_control_points(od::value& v) {
    od::array arr = array_of(v, "control_points", "an array of objects");
    std::size_t i = 0;
    for (auto element : arr) {
      const std::string path = indexed("control_points", i++);
      od::value cp_value = value_of(std::move(element), path);
      const char* at = cp_value.raw_json_token().data();
      od::object obj = object_of(cp_value, path);
      engine::ControlPoint cp;
      members(obj, path, [&](std::string_view key, const char*, od::value& m) {
        const std::string member = path + "." + std::string(key);
        if (key == "t") {
          cp.t = number_of(m, member);
        } else if (key == "lat") {
          cp.lat = number_of(m, member, -90, 90, "a latitude in degrees");
        } else if (key == "lon") {
          cp.lon = number_of(m, member, -180, 180, "a longitude in degrees");
        } else if (key == "alt") {
          if (!is_null(m, member)) cp.alt = number_of(m, member);
        } else if (key == "sigma_m") {
          if (is_null(m, member)) return;
          const char* sigma_at = m.raw_json_token().data();
          cp.sigma_m = number_of(m, member, -kInf, kInf, "a standard deviation in metres");
          if (!(cp.sigma_m > 0))
            fail(sigma_at, member,
                 "expected a positive standard deviation in metres, found " +
                     number_text(cp.sigma_m));
        } else if (key == "floor") {
          if (is_null(m, member)) return;
          const char* floor_at = m.raw_json_token().data();
          std::int64_t floor;
          if (auto e = m.get_int64().get(floor))
            fail_value(m, member, "an integer floor number", e);
          if (floor < engine::kLowestFloor || floor > engine::kHighestFloor)
            fail(floor_at, member,
                 "expected a floor number between " + std::to_string(engine::kLowestFloor) +
                     " and " + std::to_string(engine::kHighestFloor) + ", found " +
                     std::to_string(floor));
          cp.floor = static_cast<int>(floor);
        } else if (key == "name") {
          if (!is_null(m, member)) cp.name = string_of(m, member);
        } else {
          ignore("control_points[]", key);
        }
      });
      for (auto [name, value] : {std::pair{"t", cp.t}, {"lat", cp.lat}, {"lon", cp.lon}})
        if (std::isnan(value))
          fail(at, path,
               "missing member \"" + std::string(name) + "\" (t, lat and lon are required)");
      out_.session.control_points.push_back(std::move(cp));
    }
  }

  template <std::size_t N>
  std::array<double, N> fixed_numbers(od::value& v, const std::string& path) const {
    const char* at = v.raw_json_token().data();
    const std::string expected = "an array of " + std::to_string(N) + " numbers";
    od::array arr = array_of(v, path, expected);
    std::array<double, N> values{};
    std::size_t n = 0;
    for (auto element : arr) {
      od::value e = value_of(std::move(element), indexed(path, n));
      const double d = number_of(e, indexed(path, n));
      if (n < N) values[n] = d;
      ++n;
    }
    if (n != N) fail(at, path, "expected " + expected + ", found " + std::to_string(n));
    return values;
  }

  // Row-major 3x3, written flat [9] or as rows [[3],[3],[3]]; the first element decides.
  std::array<double, 9> soft_iron(od::value& v, const std::string& path) const {
    const char* at = v.raw_json_token().data();
    const std::string expected = "9 numbers or 3 rows of 3 numbers";
    od::array arr = array_of(v, path, "an array of " + expected);
    std::array<double, 9> m{};
    std::size_t n = 0;
    bool rows = false;
    for (auto element : arr) {
      const std::string item = indexed(path, n);
      od::value e = value_of(std::move(element), item);
      if (n == 0) {
        od::json_type t;
        if (auto err = e.type().get(t)) fail_malformed(err, item);
        rows = t == od::json_type::array;
      }
      if (rows) {
        od::json_type t;
        if (auto err = e.type().get(t)) fail_malformed(err, item);
        if (t != od::json_type::array)
          fail_value(e, item, "a row of 3 numbers", simdjson::INCORRECT_TYPE);
        const auto row = fixed_numbers<3>(e, item);
        if (n < 3) std::copy(row.begin(), row.end(), m.begin() + static_cast<long>(n * 3));
      } else {
        const double d = number_of(e, item);
        if (n < 9) m[n] = d;
      }
      ++n;
    }
    const std::size_t wanted = rows ? 3 : 9;
    if (n != wanted)
      fail(at, path,
           "expected " + expected + ", found " + std::to_string(n) + (rows ? " rows" : " numbers"));
    return m;
  }

  void read_calibration(od::value& v) {
    static constexpr std::string_view kKnown[] = {"mag_offset_ut",   "mag_soft_iron",
                                                  "gyro_bias_rad_s", "gyro_bias_removed",
                                                  "declination_deg", "misalignment_deg"};
    od::object obj = object_of(v, "calibration");
    engine::StoredCalibration& c = out_.session.calibration;
    members(obj, "calibration", [&](std::string_view key, const char* key_at, od::value& m) {
      const std::string path = "calibration." + std::string(key);
      if (key == "mag_offset_ut") {
        c.mag_offset_ut = fixed_numbers<3>(m, path);
      } else if (key == "mag_soft_iron") {
        c.mag_soft_iron = soft_iron(m, path);
      } else if (key == "gyro_bias_rad_s") {
        c.gyro_bias_rad_s = fixed_numbers<3>(m, path);
      } else if (key == "gyro_bias_removed") {
        // The stream is already bias-compensated (as a phone's OS delivers it): what the heading
        // filter has to find is a residual, not a raw MEMS bias.
        bool removed = false;
        if (auto e = m.get_bool().get(removed)) fail_value(m, path, "true or false", e);
        out_.session.gyroscope_bias_removed = removed;
      } else if (key == "declination_deg") {
        c.declination_deg = number_of(m, path, -180, 180, "an angle in degrees");
      } else if (key == "misalignment_deg") {
        c.misalignment_deg = number_of(m, path, -180, 180, "an angle in degrees");
      } else {
        fail(key_at, "calibration",
             "unknown member \"" + std::string(key) + "\" (known: " + join(kKnown) + ")");
      }
    });
  }
};

ParsedSession Reader::read() {
  od::object root;
  {
    od::json_type t;
    if (auto e = doc_.type().get(t)) fail_malformed(e, "");
    if (t != od::json_type::object) {
      const char* at = nullptr;
      if (doc_.current_location().get(at) != simdjson::SUCCESS) at = nullptr;
      static constexpr const char* kNames[] = {"",         "an array",      "an object", "a number",
                                               "a string", "true or false", "null"};
      fail(at, "",
           std::string("expected a JSON object at the top level, found ") +
               kNames[static_cast<int>(t)]);
    }
    if (auto e = doc_.get_object().get(root)) fail_malformed(e, "");
  }
  const char* root_at = base_;
  bool format = false, streams = false;
  engine::Session& s = out_.session;
  members(root, "", [&](std::string_view key, const char*, od::value& v) {
    if (key == "format") {
      const char* at = v.raw_json_token().data();
      const std::string f = string_of(v, "format");
      if (f != kNativeFormat)
        fail(at, "format", "expected \"traverse-session/1\", found \"" + f + "\"");
      format = true;
      s.format = f;
    } else if (key == "id") {
      if (!is_null(v, "id")) s.id = string_of(v, "id");
    } else if (key == "t0") {
      if (is_null(v, "t0")) return;
      const char* at = v.raw_json_token().data();
      const std::string text = string_of(v, "t0");
      try {
        s.t0_unix = base::parse_iso8601_utc(text);
      } catch (const std::invalid_argument& e) {
        fail(at, "t0",
             "expected an ISO 8601 UTC time like 2026-11-20T09:30:00Z, found \"" + text +
                 "\": " + e.what());
      }
    } else if (key == "device") {
      if (!is_null(v, "device")) read_device(v);
    } else if (key == "subject") {
      if (!is_null(v, "subject")) read_subject(v);
    } else if (key == "streams") {
      streams = true;
      read_streams(v);
    } else if (key == "control_points") {
      if (!is_null(v, "control_points")) read_control_points(v);
    } else if (key == "calibration") {
      if (!is_null(v, "calibration")) read_calibration(v);
    } else {
      ignore("", key);
    }
  });
  // Content after the top-level object (the iterator has not reached the end).
  const char* trailing = nullptr;
  if (doc_.current_location().get(trailing) == simdjson::SUCCESS && trailing != nullptr)
    fail(trailing, "", "malformed JSON: content after the top-level object");
  if (!format) fail(root_at, "", "missing member \"format\" (expected \"traverse-session/1\")");
  if (!streams) fail(root_at, "", "missing member \"streams\" (with at least \"accelerometer\")");
  if (!ignored_.empty()) {
    std::string note = "ignored unknown members (not used by the engine):";
    for (const auto& name : ignored_) note += " " + name;
    out_.notes.push_back(std::move(note));
  }
  return std::move(out_);
}

}  // namespace

ParsedSession parse_native_session(std::string_view bytes) {
  return read_on_demand<Reader>(bytes, "object");
}

}  // namespace traverse::api
