#include "engine/body_frame.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace traverse::engine {

Attitude attitude_from_gravity(Vec3 f_body) {
  // From f = g·(sinϕ, −cosϕ·sinθ, −cosϕ·cosθ); atan2 keeps both angles defined at any tilt.
  return {std::atan2(f_body.x, std::sqrt(f_body.y * f_body.y + f_body.z * f_body.z)),
          std::atan2(-f_body.y, -f_body.z)};
}

AttitudeTrig attitude_trig_from_gravity(Vec3 f) {
  // f = g·(sinϕ, −cosϕ·sinθ, −cosϕ·cosθ): cosϕ ≥ 0 as atan2 above makes it.
  const double yz = std::sqrt(f.y * f.y + f.z * f.z);
  const double g = std::sqrt(f.x * f.x + yz * yz);
  if (!(g > 0)) return {};
  AttitudeTrig t;
  t.sin_pitch = f.x / g;
  t.cos_pitch = yz / g;
  if (yz > 0) {
    t.sin_roll = -f.y / yz;
    t.cos_roll = -f.z / yz;
  }
  return t;
}

Attitude AttitudeTrig::angles() const {
  return {std::atan2(sin_pitch, cos_pitch), std::atan2(sin_roll, cos_roll)};
}

namespace {

Vec3 parse_axis(std::string_view axis) {
  if (axis.size() == 2 && (axis[0] == '+' || axis[0] == '-')) {
    const double sign = axis[0] == '+' ? 1.0 : -1.0;
    switch (axis[1]) {
      case 'x':
        return {sign, 0, 0};
      case 'y':
        return {0, sign, 0};
      case 'z':
        return {0, 0, sign};
      default:
        break;
    }
  }
  throw std::invalid_argument("forward_axis: expected one of +x, -x, +y, -y, +z, -z; found \"" +
                              std::string(axis) + "\"");
}

std::string describe(Vec3 v) {
  return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
}

}  // namespace

BodyFrame BodyFrame::from_forward_axis(std::string_view axis, Vec3 mean_specific_force_device) {
  const Vec3 forward = parse_axis(axis);
  const Vec3 f = mean_specific_force_device;
  const double g = norm(f);
  if (!is_finite(f) || g == 0) {
    throw std::invalid_argument("body frame: mean specific force " + describe(f) +
                                " m/s² is not a usable gravity direction");
  }
  // The accelerometer reads +g upwards at rest, so down is −f.
  const Vec3 down = -f / g;
  const double max_tilt_sin = std::sin(10.0 * std::numbers::pi / 180.0);
  if (norm(down - dot(down, forward) * forward) < max_tilt_sin) {
    throw std::invalid_argument("body frame: forward axis " + std::string(axis) +
                                " is within 10° of the vertical for mean specific force " +
                                describe(f) + " m/s²; cannot tell which device axis is down");
  }
  const std::array<Vec3, 3> device_axes{Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
  BodyFrame frame;
  frame.x_axis = forward;
  double best = -1;
  for (const Vec3& e : device_axes) {
    if (dot(e, forward) != 0) continue;
    const double d = dot(e, down);
    if (std::abs(d) > best) {
      best = std::abs(d);
      frame.z_axis = d >= 0 ? e : -e;
    }
  }
  frame.y_axis = cross(frame.z_axis, frame.x_axis);
  return frame;
}

}  // namespace traverse::engine
