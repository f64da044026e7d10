#include <charconv>
#include <cmath>
#include <cstdio>

#include "sim/simulator.hpp"

namespace traverse::sim {

namespace {

// A JSON writer just big enough for the truth: objects, arrays of numbers, strings.
class Writer {
 public:
  void number(double v) {
    if (!std::isfinite(v)) {
      out_ += "null";
      return;
    }
    char buffer[32];
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);  // shortest round trip
    out_.append(buffer, r.ptr);
  }

  void string(std::string_view s) {
    out_ += '"';
    for (const char c : s) {
      switch (c) {
        case '"':
          out_ += "\\\"";
          break;
        case '\\':
          out_ += "\\\\";
          break;
        case '\n':
          out_ += "\\n";
          break;
        case '\t':
          out_ += "\\t";
          break;
        case '\r':
          out_ += "\\r";
          break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            char u[8];
            std::snprintf(u, sizeof u, "\\u%04x", static_cast<unsigned>(c));
            out_ += u;
          } else {
            out_ += c;
          }
      }
    }
    out_ += '"';
  }

  void key(std::string_view k) {
    separator();
    string(k);
    out_ += ':';
    fresh_ = true;
  }

  void open(char bracket) {
    separator();
    out_ += bracket;
    fresh_ = true;
  }
  void close(char bracket) {
    out_ += bracket;
    fresh_ = false;
  }

  void field(std::string_view k, double v) {
    key(k);
    value(v);
  }
  void field(std::string_view k, std::string_view v) {
    key(k);
    separator();
    string(v);
  }
  void value(double v) {
    separator();
    number(v);
  }

  template <class Range>
  void numbers(std::string_view k, const Range& values) {
    key(k);
    open('[');
    for (const double v : values) value(v);
    close(']');
  }

  template <class Items, class Get>
  void column(std::string_view k, const Items& items, Get get) {
    key(k);
    open('[');
    for (const auto& item : items) value(get(item));
    close(']');
  }

  void intervals(std::string_view k, const Intervals& v) {
    key(k);
    open('[');
    for (const auto& [a, b] : v) {
      open('[');
      value(a);
      value(b);
      close(']');
    }
    close(']');
  }

  std::string take() { return std::move(out_); }

 private:
  // A comma before every element but the first of its container and the value after a key.
  void separator() {
    if (!fresh_) out_ += ',';
    fresh_ = false;
  }

  std::string out_;
  bool fresh_ = true;
};

}  // namespace

std::string truth_to_json(const Truth& t) {
  Writer w;
  w.open('{');
  w.field("scenario", t.scenario);
  w.field("lat0", t.lat0);
  w.field("lon0", t.lon0);
  w.field("h0", t.h0);
  w.field("t0_unix", t.t0_unix);
  w.key("field");
  w.open('{');
  w.field("north_nt", t.field.north_nt);
  w.field("east_nt", t.field.east_nt);
  w.field("down_nt", t.field.down_nt);
  w.close('}');
  w.field("placement", t.placement);
  w.field("forward_axis", t.forward_axis);
  w.field("misalignment_deg", t.misalignment_deg);
  w.field("device_height_m", t.device_height_m);
  w.field("height_m", t.height_m);
  w.field("step_a", t.step_a);
  w.field("step_b", t.step_b);
  w.field("step_sigma_m", t.step_sigma_m);
  w.field("gravity_m_s2", t.gravity_m_s2);
  w.field("duration_s", t.duration_s);
  w.field("distance_m", t.distance_m);
  w.numbers("gyro_bias_rad_s", t.gyro_bias_rad_s);
  w.numbers("accel_bias_m_s2", t.accel_bias_m_s2);
  w.numbers("hard_iron_ut", t.hard_iron_ut);
  w.numbers("soft_iron", t.soft_iron);
  w.intervals("disturbed", t.disturbed);
  w.intervals("gnss_outages", t.gnss_outages);
  w.intervals("still", t.still);
  w.key("steps");  // columnar, like the session streams
  w.open('{');
  w.column("t", t.steps, [](const TruthStep& s) { return s.t; });
  w.column("e_m", t.steps, [](const TruthStep& s) { return s.e_m; });
  w.column("n_m", t.steps, [](const TruthStep& s) { return s.n_m; });
  w.column("length_m", t.steps, [](const TruthStep& s) { return s.length_m; });
  w.column("azimuth_deg", t.steps, [](const TruthStep& s) { return s.azimuth_deg; });
  w.column("frequency_hz", t.steps, [](const TruthStep& s) { return s.frequency_hz; });
  w.close('}');
  w.key("path");
  w.open('{');
  w.column("t", t.path, [](const TruthSample& s) { return s.t; });
  w.column("e_m", t.path, [](const TruthSample& s) { return s.e_m; });
  w.column("n_m", t.path, [](const TruthSample& s) { return s.n_m; });
  w.column("u_m", t.path, [](const TruthSample& s) { return s.u_m; });
  w.column("heading_deg", t.path, [](const TruthSample& s) { return s.heading_deg; });
  w.close('}');
  w.close('}');
  return w.take();
}

}  // namespace traverse::sim
