#include "engine/validation.hpp"

#include <cmath>
#include <cstdio>

namespace traverse::engine {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// A stream mostly unusable cannot be reconstructed from: reject rather than guess.
constexpr double kMaxDroppedFraction = 0.1;

// The instants a step's ISO 8601 time can say: 0000-01-01 to 9999-12-31 (four-digit years).
constexpr double kFirstDateS = -62167219200.0, kEndDateS = 253402300800.0;

}  // namespace

StreamLimits limits_for(std::string_view stream) {
  if (stream == "accelerometer") return {160.0, 0, 0, 0.5, "m/s²"};  // 16 g
  if (stream == "gyroscope") return {35.0, 0, 0, 0.5, "rad/s"};      // 2000 °/s
  if (stream == "magnetometer") return {5000.0, 0, 0, 1.0, "µT"};    // 100× the Earth's
  if (stream == "barometer") return {0, 250.0, 1150.0, 10.0, "hPa"};
  return {};
}

StreamValidator::StreamValidator(std::string stream, StreamLimits limits)
    : stream_(std::move(stream)), limits_(limits) {}

void StreamValidator::report(Severity s, std::string_view kind, std::string_view field,
                             double value, std::string message) {
  for (auto& i : issues_) {
    if (i.kind == kind) {
      ++i.count;
      if (s == Severity::error) i.severity = s;
      return;
    }
  }
  issues_.push_back(
      {s, stream_, seen_ - 1, std::string(field), value, std::string(kind), std::move(message), 1});
}

bool StreamValidator::check(double t, const double* values, const char* const* fields, int n) {
  ++seen_;
  const std::size_t i = seen_ - 1;
  auto at = [&] { return stream_ + "[" + std::to_string(i) + "]"; };  // only when reporting
  if (!std::isfinite(t)) {
    report(Severity::error, "non_finite_time", "t", t,
           at() + ".t = " + num(t) + ": time must be a finite number of seconds");
    return false;
  }
  if (have_prev_) {
    if (t < t_prev_) {
      report(Severity::error, "time_backwards", "t", t,
             at() + ".t = " + num(t) + " is before the previous sample's t = " + num(t_prev_) +
                 ": time must increase");
      return false;
    }
    if (t == t_prev_) {
      report(
          Severity::warning, "duplicate", "t", t,
          at() + ".t = " + num(t) + " repeats the previous sample's time; the sample is dropped");
      return false;
    }
    if (limits_.max_gap_s > 0 && t - t_prev_ > limits_.max_gap_s) {
      report(Severity::warning, "gap", "t", t,
             at() + ": gap of " + num(t - t_prev_) + " s after t = " + num(t_prev_) +
                 " (more than " + num(limits_.max_gap_s) + " s without a sample)");
    }
  }
  for (int k = 0; k < n; ++k) {
    const double v = values[k];
    if (!std::isfinite(v)) {
      report(Severity::warning, "non_finite", fields[k], v,
             at() + "." + fields[k] + " = " + num(v) + " at t = " + num(t) +
                 ": not a finite number; the sample is dropped");
      return false;
    }
    const bool out_abs = limits_.max_abs > 0 && std::abs(v) > limits_.max_abs;
    const bool out_range = (limits_.min_value != 0 || limits_.max_value != 0) &&
                           (v < limits_.min_value || v > limits_.max_value);
    if (out_abs || out_range) {
      const std::string expected = out_abs
                                       ? "|value| ≤ " + num(limits_.max_abs)
                                       : num(limits_.min_value) + " … " + num(limits_.max_value);
      report(Severity::warning, "impossible", fields[k], v,
             at() + "." + fields[k] + " = " + num(v) + " " + limits_.unit + " at t = " + num(t) +
                 ": impossible for this sensor (expected " + expected + " " + limits_.unit +
                 "); the sample is dropped");
      return false;
    }
  }
  t_prev_ = t;
  have_prev_ = true;
  ++accepted_;
  return true;
}

bool ValidationReport::usable() const {
  for (const auto& i : issues)
    if (i.severity == Severity::error) return false;
  return true;
}

std::string ValidationReport::first_error() const {
  for (const auto& i : issues)
    if (i.severity == Severity::error) return describe(i);
  return {};
}

std::size_t ValidationReport::warnings() const {
  std::size_t n = 0;
  for (const auto& i : issues) n += i.severity == Severity::warning;
  return n;
}

std::string describe(const ValidationIssue& i) {
  std::string s = i.message;
  if (i.count > 1) s += " (and " + std::to_string(i.count - 1) + " more like it)";
  return s;
}

namespace {

void check_vec3(const std::string& name, const Vec3Series& s, ValidationReport& r) {
  static const char* const kFields[] = {"x", "y", "z"};
  StreamValidator v(name, limits_for(name));
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double xyz[3] = {s.x[i], s.y[i], s.z[i]};
    v.check(s.t[i], xyz, kFields, 3);
  }
  r.issues.insert(r.issues.end(), v.issues().begin(), v.issues().end());
  if (v.seen() > 0 && static_cast<double>(v.dropped()) > kMaxDroppedFraction * v.seen()) {
    r.issues.push_back({Severity::error, name, 0, "", 0, "mostly_unusable",
                        name + ": " + std::to_string(v.dropped()) + " of " +
                            std::to_string(v.seen()) +
                            " samples are unusable (more than 10 %); the stream cannot be used",
                        1});
  }
}

}  // namespace

ValidationReport validate(const Session& s) {
  ValidationReport r;
  if (s.accelerometer.size() < 2) {
    r.issues.push_back({Severity::error, "accelerometer", 0, "t", 0, "missing",
                        "accelerometer: expected at least 2 samples, found " +
                            std::to_string(s.accelerometer.size()) +
                            " (the steps are found in the accelerometer stream)",
                        1});
  }
  check_vec3("accelerometer", s.accelerometer, r);
  check_vec3("gyroscope", s.gyroscope, r);
  check_vec3("magnetometer", s.magnetometer, r);
  {
    static const char* const kFields[] = {"pressure_hpa"};
    StreamValidator v("barometer", limits_for("barometer"));
    for (std::size_t i = 0; i < s.barometer.size(); ++i)
      v.check(s.barometer.t[i], &s.barometer.pressure_hpa[i], kFields, 1);
    r.issues.insert(r.issues.end(), v.issues().begin(), v.issues().end());
  }
  {
    static const char* const kFields[] = {"lat", "lon"};
    StreamValidator v("gnss", {});
    for (std::size_t i = 0; i < s.gnss.size(); ++i) {
      const double ll[2] = {s.gnss.lat[i], s.gnss.lon[i]};
      if (v.check(s.gnss.t[i], ll, kFields, 2) && (std::abs(ll[0]) > 90 || std::abs(ll[1]) > 180))
        r.issues.push_back({Severity::warning, "gnss", i, "lat", ll[0], "impossible",
                            "gnss[" + std::to_string(i) + "]: lat/lon " + num(ll[0]) + ", " +
                                num(ll[1]) + " out of range; the fix is ignored",
                            1});
    }
    r.issues.insert(r.issues.end(), v.issues().begin(), v.issues().end());
  }
  if (s.t0_unix) {
    // The first time of a stream whose date cannot be written (the rest would follow it).
    auto check_dates = [&](const char* name, std::size_t n, auto time_of) {
      for (std::size_t i = 0; i < n; ++i) {
        const double t = time_of(i), when = *s.t0_unix + t;
        if (when >= kFirstDateS && when < kEndDateS) continue;
        r.issues.push_back({Severity::error, name, i, "t", t, "date_out_of_range",
                            std::string(name) + "[" + std::to_string(i) + "].t = " + num(t) +
                                ": t0 + t is " +
                                (when < kFirstDateS ? "before the year 0" : "after the year 9999") +
                                " (t counts seconds from t0)",
                            1});
        return;
      }
    };
    auto column = [](const std::vector<double>& t) { return [&t](std::size_t i) { return t[i]; }; };
    check_dates("accelerometer", s.accelerometer.t.size(), column(s.accelerometer.t));
    check_dates("gyroscope", s.gyroscope.t.size(), column(s.gyroscope.t));
    check_dates("magnetometer", s.magnetometer.t.size(), column(s.magnetometer.t));
    check_dates("barometer", s.barometer.t.size(), column(s.barometer.t));
    check_dates("gnss", s.gnss.t.size(), column(s.gnss.t));
    check_dates("control_points", s.control_points.size(),
                [&s](std::size_t i) { return s.control_points[i].t; });
  }
  // An altitude (NaN: unknown) the place, the Earth's field and the floors are computed from.
  auto check_altitude = [&](const char* name, std::size_t i, double alt) {
    if (std::isnan(alt) || (alt >= kLowestAltitudeM && alt <= kHighestAltitudeM)) return;
    r.issues.push_back({Severity::error, name, i, "alt", alt, "impossible_altitude",
                        std::string(name) + "[" + std::to_string(i) + "].alt = " + num(alt) +
                            ": expected a height in metres between " + num(kLowestAltitudeM) +
                            " and " + num(kHighestAltitudeM),
                        1});
  };
  for (std::size_t i = 0; i < s.gnss.alt.size(); ++i) check_altitude("gnss", i, s.gnss.alt[i]);
  for (std::size_t i = 0; i < s.control_points.size(); ++i)
    check_altitude("control_points", i, s.control_points[i].alt);
  for (std::size_t i = 0; i < s.control_points.size(); ++i) {
    const auto& c = s.control_points[i];
    if (!std::isfinite(c.t) || !std::isfinite(c.lat) || !std::isfinite(c.lon))
      r.issues.push_back(
          {Severity::error, "control_points", i, "t", c.t, "non_finite",
           "control_points[" + std::to_string(i) + "]: t, lat and lon must be finite numbers", 1});
  }
  return r;
}

}  // namespace traverse::engine
