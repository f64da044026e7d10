#pragma once
// The session model: what a device recorded, independent of the wire format it came in.
// Streams are columnar (one vector per field) like the native upload, unevenly sampled, each on
// its own clock expressed in seconds since t0.
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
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

// Where the device is carried. traverse-session/1 names the first seven (formats.md); the
// simulator also carries a phone in a back pocket and in a hand swinging at the side. The engine
// tells the belt and the hand (held in front, read while walking) from all the others.
enum class DevicePlacement {
  belt,
  hand,
  pocket,
  bag,
  chest,
  ear,
  unknown,
  back_pocket,
  swinging_hand
};

constexpr std::string_view to_string(DevicePlacement p) {
  switch (p) {
    case DevicePlacement::belt:
      return "belt";
    case DevicePlacement::hand:
      return "hand";
    case DevicePlacement::pocket:
      return "pocket";
    case DevicePlacement::bag:
      return "bag";
    case DevicePlacement::chest:
      return "chest";
    case DevicePlacement::ear:
      return "ear";
    case DevicePlacement::unknown:
      return "unknown";
    case DevicePlacement::back_pocket:
      return "back-pocket";
    case DevicePlacement::swinging_hand:
      return "swinging-hand";
  }
  return "unknown";
}

constexpr std::optional<DevicePlacement> placement_from_string(std::string_view s) {
  for (auto p :
       {DevicePlacement::belt, DevicePlacement::hand, DevicePlacement::pocket, DevicePlacement::bag,
        DevicePlacement::chest, DevicePlacement::ear, DevicePlacement::unknown,
        DevicePlacement::back_pocket, DevicePlacement::swinging_hand})
    if (to_string(p) == s) return p;
  return std::nullopt;
}

// The device as the recording describes it (the stored account is db::DeviceRecord).
struct Device {
  std::string id, model;
  DevicePlacement placement = DevicePlacement::unknown;
  std::string forward_axis = "+y";  // device axis roughly along the walking direction
};

struct Subject {  // the walker, as the recording describes them (stored: db::SubjectRecord)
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
