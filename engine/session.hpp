#pragma once
// The session model: what a device recorded, independent of the wire format it came in.
// Streams are columnar (one vector per field) like the native upload, unevenly sampled, each on
// its own clock expressed in seconds since t0.
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace traverse::engine {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Vec3Series {  // accelerometer m/s² (gravity included), gyroscope rad/s, magnetometer µT
  std::vector<double> t, x, y, z;
  std::size_t size() const { return t.size(); }
  bool empty() const { return t.empty(); }
};

struct PressureSeries {
  std::vector<double> t, pressure_hpa;
  std::size_t size() const { return t.size(); }
  bool empty() const { return t.empty(); }
};

struct GnssFix {  // one fix, as the engine takes it live
  double t = kNaN, lat = kNaN, lon = kNaN, alt = kNaN, h_acc_m = kNaN;
  double speed_m_s = kNaN;  // reported (Doppler), when the receiver gives it
};

struct GnssSeries {  // optional fields hold NaN where the device did not report them
  std::vector<double> t, lat, lon, alt, h_acc_m, v_acc_m, speed_mps, course_deg;
  std::size_t size() const { return t.size(); }
  bool empty() const { return t.empty(); }
};

// Floor numbers a building can have (the deepest basements, the tallest towers), so that counting
// storeys from one cannot overflow.
inline constexpr int kLowestFloor = -100, kHighestFloor = 500;

struct ControlPoint {  // a known point the walker passed: survey mark, landmark
  double t = kNaN;
  double lat = kNaN, lon = kNaN, alt = kNaN;
  double sigma_m = 0.5;
  std::optional<int> floor;
  std::string name;
};

struct Device {
  std::string id, model;
  std::string placement = "unknown";  // belt, hand, pocket, bag, chest, ear, unknown
  std::string forward_axis = "+y";    // device axis roughly along the walking direction
};

struct Subject {
  std::string id;
  double height_m = kNaN, leg_length_m = kNaN;
};

// A stored calibration of the device (formats.md §1 "calibration"); every part optional.
struct StoredCalibration {
  std::optional<std::array<double, 3>> mag_offset_ut;  // hard iron
  std::optional<std::array<double, 9>> mag_soft_iron;  // row-major 3x3, applied after offset
  std::optional<std::array<double, 3>> gyro_bias_rad_s;
  std::optional<double> declination_deg;   // per-session override of the WMM
  std::optional<double> misalignment_deg;  // forward axis vs walking direction
};

struct Session {
  std::string format;             // "traverse-session/1", "getsensordata", ...
  std::string id;                 // client id, may be empty
  std::optional<double> t0_unix;  // UTC instant of t = 0, seconds since 1970 (when known)
  Device device;
  Subject subject;
  Vec3Series accelerometer, gyroscope, magnetometer;
  PressureSeries barometer;
  GnssSeries gnss;
  std::vector<ControlPoint> control_points;
  StoredCalibration calibration;
  // The gyroscope stream is one the phone's OS has already removed the bias from (Android's
  // TYPE_GYROSCOPE, as GetSensorData and Sensor Logger record it, against _UNCALIBRATED).
  bool gyroscope_bias_removed = false;
};

}  // namespace traverse::engine
