#pragma once
// A small synthetic session for the Sensor Logger tests: 100 Hz motion sensors with a walking
// bounce, 1 Hz barometer and GNSS (two fixes without a horizontal accuracy).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/session.hpp"

namespace traverse::testing {

inline engine::Session synthetic_walk(double seconds = 10.0) {
  engine::Session s;
  s.format = "test";
  s.t0_unix = 1'767'225'600.123456;
  s.device.id = "phone-7";
  s.device.model = "Pixel, 8";  // a comma: Metadata.csv must quote it
  for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
    const double t = i * 0.01;
    const double bounce = 1.5 * std::sin(2 * M_PI * 1.8 * t);
    s.accelerometer.t.push_back(t);
    s.accelerometer.x.push_back(0.3 * std::sin(2 * M_PI * 0.9 * t));
    s.accelerometer.y.push_back(4.2 + 0.2 * bounce);
    s.accelerometer.z.push_back(8.8 + bounce);
    s.gyroscope.t.push_back(t + 0.002);
    s.gyroscope.x.push_back(0.01 * std::cos(t));
    s.gyroscope.y.push_back(-0.02);
    s.gyroscope.z.push_back(0.1 * std::sin(0.5 * t));
    s.magnetometer.t.push_back(t + 0.004);
    s.magnetometer.x.push_back(20.0 + std::sin(t));
    s.magnetometer.y.push_back(-5.0);
    s.magnetometer.z.push_back(-40.0 + 0.1 * t);
  }
  for (int i = 0; i < static_cast<int>(seconds); ++i) {
    const double t = i + 0.5;
    s.barometer.t.push_back(t);
    s.barometer.pressure_hpa.push_back(1013.25 - 0.01 * i);
    s.gnss.t.push_back(t);
    s.gnss.lat.push_back(47.3769 + 1e-5 * i);
    s.gnss.lon.push_back(8.5417 + 2e-5 * i);
    s.gnss.alt.push_back(450.0 + 0.1 * i);
    s.gnss.h_acc_m.push_back(i == 2 || i == 5 ? engine::kNaN : 4.0 + 0.5 * i);
    s.gnss.v_acc_m.push_back(6.0);
    s.gnss.speed_mps.push_back(1.3);
    s.gnss.course_deg.push_back(i == 0 ? engine::kNaN : 63.0);
  }
  return s;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace traverse::testing
