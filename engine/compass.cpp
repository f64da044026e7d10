#include "engine/compass.hpp"

#include <cmath>
#include <numbers>

namespace traverse::engine {

Vec3 level(Vec3 b, Attitude a) {
  return level(
      b, AttitudeTrig{std::sin(a.pitch), std::cos(a.pitch), std::sin(a.roll), std::cos(a.roll)});
}

Vec3 level(Vec3 b, const AttitudeTrig& t) {
  const double cp = t.cos_pitch, sp = t.sin_pitch, cr = t.cos_roll, sr = t.sin_roll;
  // Rx(θ) first (undo the roll), then Ry(ϕ) (undo the pitch).
  const double y = b.y * cr - b.z * sr;
  const double z_rolled = b.y * sr + b.z * cr;
  return {b.x * cp + z_rolled * sp, y, -b.x * sp + z_rolled * cp};
}

HorizontalField tilt_compensate(Vec3 b_body, Attitude a) {
  const Vec3 h = level(b_body, a);
  return {h.x, h.y};
}

double magnetic_azimuth(HorizontalField h) {
  const double alpha = std::atan2(-h.y, h.x);  // (−π, π]
  const double wrapped = alpha < 0 ? alpha + 2 * std::numbers::pi : alpha;
  return wrapped >= 2 * std::numbers::pi ? 0.0 : wrapped;
}

double magnetic_dip(Vec3 b_body, Attitude a) {
  return dip_of(level(b_body, a));
}

double dip_of(Vec3 h) {
  return std::atan2(h.z, std::sqrt(h.x * h.x + h.y * h.y));
}

namespace {

// ∂α/∂θ and ∂α/∂ϕ: the derivation in compass.hpp, from Δα = (Hy·ΔHx − Hx·ΔHy) / H².
struct AzimuthSensitivity {
  double roll, pitch;
};

AzimuthSensitivity sensitivity(double azimuth, double dip, double pitch) {
  const double t = std::tan(dip);
  return {std::sin(pitch) + std::cos(pitch) * t * std::cos(azimuth), -t * std::sin(azimuth)};
}

}  // namespace

double azimuth_error(double d_roll, double d_pitch, double azimuth, double dip, double pitch) {
  const AzimuthSensitivity s = sensitivity(azimuth, dip, pitch);
  return s.roll * d_roll + s.pitch * d_pitch;
}

double azimuth_sigma(double sigma_roll, double sigma_pitch, double azimuth, double dip,
                     double pitch) {
  const AzimuthSensitivity s = sensitivity(azimuth, dip, pitch);
  return std::hypot(s.roll * sigma_roll, s.pitch * sigma_pitch);
}

}  // namespace traverse::engine
