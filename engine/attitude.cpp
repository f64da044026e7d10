#include "engine/attitude.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::engine {

namespace {
constexpr double kGravity = 9.80665;
constexpr double kMaxDt = 0.5;  // longer gaps restart rather than integrate across
}  // namespace

void GravityEstimate::update_gyro(double t, Vec3 w) {
  const double dt = t - t_gyro;
  t_gyro = t;
  if (!gyro_seen) {
    gyro_seen = true;
    return;
  }
  if (!initialised || dt <= 0 || dt > kMaxDt) return;
  // A small rotation keeps |u| = 1 to second order (|u|² grows by dt²|ω×u|²): renormalising
  // every eighth sample bounds that below 1e-3 for any turn a walker makes.
  up = up - dt * cross(w, up);
  if ((++rotations_ & 7) == 0) up = up / norm(up);
}

void GravityEstimate::update_accel(double t, Vec3 f) {
  const double dt = std::clamp(t - t_accel, 0.0, kMaxDt);
  t_accel = t;
  const double m = norm(f);
  if (!(m > 1e-6)) return;
  const Vec3 measured = f / m;
  if (!initialised) {
    up = measured;
    initialised = true;
    return;
  }
  const double tau = gyro_seen ? settings.tau_with_gyro_s : settings.tau_accel_only_s;
  const double off = std::abs(m - kGravity) / settings.gate_mps2;
  const double k = (dt / (tau + dt)) / (1.0 + off * off);
  const Vec3 u = up + k * (measured - up);
  const double n = norm(u);
  if (n > 1e-9) up = u / n;
}

}  // namespace traverse::engine
