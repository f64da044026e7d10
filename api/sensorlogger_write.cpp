// Sessions written the way Sensor Logger exports and pushes them (Android conventions), so the
// tests and the server's tests can feed simulated walks through the real readers.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "api/json_writer.hpp"
#include "api/sensorlogger.hpp"
#include "api/sensorlogger_push.hpp"
#include "api/zip_writer.hpp"

namespace traverse::api {
namespace {

constexpr std::int64_t kDefaultT0Ns = 1'767'225'600'000'000'000;  // 2026-01-01T00:00:00Z

std::int64_t t0_ns_of(const engine::Session& s) {
  return s.t0_unix ? std::llround(*s.t0_unix * 1e9) : kDefaultT0Ns;
}

std::int64_t time_ns(std::int64_t t0_ns, double t) {
  return t0_ns + std::llround(t * 1e9);
}

void number(std::string& out, double v) {
  if (!std::isfinite(v)) return;  // an empty field: no value
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void integer(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// Gravity as a phone's sensor fusion would separate it, approximately: the accelerometer
// low-passed by a first-order filter (time constant kGravityTau_s), run forwards and then
// backwards so that it has no lag. Only its slow part matters: the reader adds it back to
// Accelerometer.csv (= total − this gravity), which restores the total exactly up to rounding.
constexpr double kGravityTau_s = 0.5;

engine::Vec3Series gravity_of(const engine::Vec3Series& a) {
  engine::Vec3Series g = a;
  const std::size_t n = a.size();
  auto pass = [&](std::vector<double>& c, bool forward) {
    for (std::size_t k = 1; k < n; ++k) {
      const std::size_t i = forward ? k : n - 1 - k, prev = forward ? k - 1 : n - k;
      const double dt = std::abs(a.t[i] - a.t[prev]);
      const double alpha = dt / (kGravityTau_s + dt);
      c[i] = c[prev] + alpha * (c[i] - c[prev]);
    }
  };
  for (auto* c : {&g.x, &g.y, &g.z}) {
    pass(*c, true);
    pass(*c, false);
  }
  return g;
}

std::string vec3_csv(const engine::Vec3Series& v, std::int64_t t0,
                     const engine::Vec3Series* minus = nullptr) {
  std::string out = "time,seconds_elapsed,z,y,x\n";
  out.reserve(v.size() * 80);
  for (std::size_t i = 0; i < v.size(); ++i) {
    integer(out, time_ns(t0, v.t[i]));
    out += ',';
    number(out, v.t[i]);
    const double d[3] = {minus ? minus->z[i] : 0, minus ? minus->y[i] : 0, minus ? minus->x[i] : 0};
    const double c[3] = {v.z[i], v.y[i], v.x[i]};
    for (int k = 0; k < 3; ++k) {
      out += ',';
      number(out, c[k] - d[k]);
    }
    out += '\n';
  }
  return out;
}

double or_invalid(double v) {
  return std::isfinite(v) ? v : -1.0;
}  // the app's "invalid"

}  // namespace

std::string write_sensorlogger_zip(const engine::Session& s, bool with_total_acceleration,
                                   std::string_view folder) {
  if (s.accelerometer.empty())
    throw std::invalid_argument("a Sensor Logger export needs accelerometer samples");
  const std::int64_t t0 = t0_ns_of(s);
  const std::string dir = folder.empty() ? std::string() : std::string(folder) + "/";
  ZipWriter zip;
  if (with_total_acceleration) {
    zip.add(dir + "TotalAcceleration.csv", vec3_csv(s.accelerometer, t0));
  } else {
    const engine::Vec3Series g = gravity_of(s.accelerometer);
    zip.add(dir + "Accelerometer.csv", vec3_csv(s.accelerometer, t0, &g));
    zip.add(dir + "Gravity.csv", vec3_csv(g, t0));
  }
  if (!s.gyroscope.empty()) zip.add(dir + "Gyroscope.csv", vec3_csv(s.gyroscope, t0));
  if (!s.magnetometer.empty()) zip.add(dir + "Magnetometer.csv", vec3_csv(s.magnetometer, t0));
  if (!s.barometer.empty()) {
    std::string out = "time,seconds_elapsed,relativeAltitude,pressure\n";
    const double p0 = s.barometer.pressure_hpa.front();
    for (std::size_t i = 0; i < s.barometer.size(); ++i) {
      const double p = s.barometer.pressure_hpa[i];
      integer(out, time_ns(t0, s.barometer.t[i]));
      out += ',';
      number(out, s.barometer.t[i]);
      out += ',';
      number(out, 44330.0 * (1.0 - std::pow(p / p0, 1.0 / 5.255)));  // ISA, as a phone shows it
      out += ',';
      number(out, p);
      out += '\n';
    }
    zip.add(dir + "Barometer.csv", out);
  }
  if (!s.gnss.empty()) {
    const engine::GnssSeries& g = s.gnss;
    std::string out =
        "time,seconds_elapsed,bearingAccuracy,speedAccuracy,verticalAccuracy,horizontalAccuracy,"
        "speed,bearing,altitude,longitude,latitude\n";
    for (std::size_t i = 0; i < g.size(); ++i) {
      integer(out, time_ns(t0, g.t[i]));
      for (double v : {g.t[i], -1.0, -1.0, or_invalid(g.v_acc_m[i]), or_invalid(g.h_acc_m[i]),
                       or_invalid(g.speed_mps[i]), or_invalid(g.course_deg[i]), g.alt[i], g.lon[i],
                       g.lat[i]}) {
        out += ',';
        number(out, v);
      }
      out += '\n';
    }
    zip.add(dir + "Location.csv", out);
  }
  std::string meta =
      "version,device name,device id,recording epoch time,platform,standardisation\n";
  auto csv_text = [](const std::string& v) {
    return v.find_first_of(",\"") == std::string::npos ? v : "\"" + v + "\"";
  };
  meta += "3," + csv_text(s.device.model.empty() ? "traverse-sim" : s.device.model) + "," +
          csv_text(s.device.id) + ",";
  integer(meta, t0 / 1'000'000);
  meta += ",android,false\n";
  zip.add(dir + "Metadata.csv", meta);
  return zip.finish();
}

std::string write_sensorlogger_json(const engine::Session& s) {
  const std::int64_t t0 = t0_ns_of(s);
  JsonWriter w;
  w.open('[');
  std::string text;
  auto str = [&](double v) -> const std::string& {
    text.clear();
    number(text, v);
    return text;
  };
  auto stamp = [&](const char* sensor, double t) {
    w.open('{');
    w.field("sensor", sensor);
    text.clear();
    integer(text, time_ns(t0, t));
    w.field("time", std::string_view(text));
    w.field("seconds_elapsed", std::string_view(str(t)));
  };
  auto vec3 = [&](const char* sensor, const engine::Vec3Series& v) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      stamp(sensor, v.t[i]);
      w.field("z", std::string_view(str(v.z[i])));
      w.field("y", std::string_view(str(v.y[i])));
      w.field("x", std::string_view(str(v.x[i])));
      w.close('}');
    }
  };
  vec3("TotalAcceleration", s.accelerometer);
  vec3("Gyroscope", s.gyroscope);
  vec3("Magnetometer", s.magnetometer);
  for (std::size_t i = 0; i < s.barometer.size(); ++i) {
    stamp("Barometer", s.barometer.t[i]);
    w.field("pressure", std::string_view(str(s.barometer.pressure_hpa[i])));
    w.close('}');
  }
  const engine::GnssSeries& g = s.gnss;
  for (std::size_t i = 0; i < g.size(); ++i) {
    stamp("Location", g.t[i]);
    w.field("latitude", std::string_view(str(g.lat[i])));
    w.field("longitude", std::string_view(str(g.lon[i])));
    w.field("altitude", std::string_view(str(g.alt[i])));
    w.field("horizontalAccuracy", std::string_view(str(or_invalid(g.h_acc_m[i]))));
    w.field("verticalAccuracy", std::string_view(str(or_invalid(g.v_acc_m[i]))));
    w.field("speed", std::string_view(str(or_invalid(g.speed_mps[i]))));
    w.field("bearing", std::string_view(str(or_invalid(g.course_deg[i]))));
    w.close('}');
  }
  w.open('{');
  w.field("sensor", "Metadata");
  w.field("platform", "android");
  w.field("device name", std::string_view(s.device.model));
  w.field("device id", std::string_view(s.device.id));
  w.close('}');
  w.close(']');
  return w.take();
}

std::vector<std::string> write_sensorlogger_push(const engine::Session& s,
                                                 const std::string& session_id,
                                                 const std::string& device_id, double batch_s) {
  if (!(batch_s > 0)) throw std::invalid_argument("batch_s must be positive");
  const std::int64_t t0 = t0_ns_of(s);
  // Every reading with its batch index, then one message per batch.
  struct Reading {
    double t;
    int kind;  // 0 totalacceleration, 1 gyroscope, 2 magnetometer, 3 barometer, 4 location
    std::size_t i;
  };
  std::vector<Reading> all;
  const engine::Vec3Series* vec[3] = {&s.accelerometer, &s.gyroscope, &s.magnetometer};
  for (int k = 0; k < 3; ++k)
    for (std::size_t i = 0; i < vec[k]->size(); ++i) all.push_back({vec[k]->t[i], k, i});
  for (std::size_t i = 0; i < s.barometer.size(); ++i) all.push_back({s.barometer.t[i], 3, i});
  for (std::size_t i = 0; i < s.gnss.size(); ++i) all.push_back({s.gnss.t[i], 4, i});
  std::stable_sort(all.begin(), all.end(),
                   [](const Reading& a, const Reading& b) { return a.t < b.t; });
  std::vector<std::string> messages;
  if (all.empty()) return messages;
  static constexpr const char* kNames[] = {"totalacceleration", "gyroscope", "magnetometer",
                                           "barometer", "location"};
  const double start = all.front().t;
  std::size_t next = 0;
  for (std::int64_t id = 0; next < all.size(); ++id) {
    const double end = start + static_cast<double>(id + 1) * batch_s;
    JsonWriter w;
    w.open('{');
    w.key("messageId");
    w.raw_value(std::to_string(id));
    w.field("sessionId", std::string_view(session_id));
    w.field("deviceId", std::string_view(device_id));
    w.key("payload");
    w.open('[');
    for (; next < all.size() && all[next].t < end; ++next) {
      const Reading& r = all[next];
      w.open('{');
      w.field("name", kNames[r.kind]);
      w.key("time");
      w.raw_value(std::to_string(time_ns(t0, r.t)));
      w.key("values");
      w.open('{');
      if (r.kind < 3) {
        w.field("x", vec[r.kind]->x[r.i]);
        w.field("y", vec[r.kind]->y[r.i]);
        w.field("z", vec[r.kind]->z[r.i]);
      } else if (r.kind == 3) {
        w.field("pressure", s.barometer.pressure_hpa[r.i]);
      } else {
        const engine::GnssSeries& g = s.gnss;
        w.field("latitude", g.lat[r.i]);
        w.field("longitude", g.lon[r.i]);
        w.field("altitude", g.alt[r.i]);
        w.field("horizontalAccuracy", or_invalid(g.h_acc_m[r.i]));
        w.field("verticalAccuracy", or_invalid(g.v_acc_m[r.i]));
        w.field("speed", or_invalid(g.speed_mps[r.i]));
        w.field("bearing", or_invalid(g.course_deg[r.i]));
      }
      w.close('}');
      if (r.kind < 3) w.field("accuracy", 3);
      w.close('}');
    }
    w.close(']');
    w.close('}');
    messages.push_back(w.take());
  }
  return messages;
}

}  // namespace traverse::api
