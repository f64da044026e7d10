#include "engine/heading_filter.hpp"

#include <cmath>
#include <numbers>

namespace traverse {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

double wrap_pi(double a) {
  a = std::fmod(a + std::numbers::pi, 2 * std::numbers::pi);
  if (a <= 0) a += 2 * std::numbers::pi;
  return a - std::numbers::pi;
}

double wrap_2pi(double a) {
  a = std::fmod(a, 2 * std::numbers::pi);
  if (a < 0) a += 2 * std::numbers::pi;
  return a >= 2 * std::numbers::pi ? 0.0 : a;  // −1e−17 + 2π rounds to 2π
}

void HeadingFilter::initialise(double offset_rad, double sigma_rad, bool bias_known) {
  o = offset_rad;
  b = 0;
  const double sb =
      (bias_known ? settings.initial_bias_sigma_deg_s : settings.unknown_bias_sigma_deg_s) * kDeg;
  p_oo = sigma_rad * sigma_rad;
  p_ob = 0;
  p_bb = sb * sb;
  initialised = true;
}

void HeadingFilter::predict(double dt) {
  if (!initialised || dt <= 0) return;
  // x' = F x with F = [[1, −dt], [0, 1]]
  const double arw = settings.angle_random_walk_deg_sqrt_s * kDeg;
  const double brw = settings.bias_random_walk_deg_s_sqrt_s * kDeg;
  o -= b * dt;
  const double poo = p_oo - 2 * dt * p_ob + dt * dt * p_bb;
  const double pob = p_ob - dt * p_bb;
  p_oo = poo + arw * arw * dt + brw * brw * dt * dt * dt / 3;
  p_ob = pob - brw * brw * dt * dt / 2;
  p_bb += brw * brw * dt;
}

double HeadingFilter::innovation(double z) const {
  return wrap_pi(z - o);
}

double HeadingFilter::innovation_sigma(double sz) const {
  return std::sqrt(p_oo + sz * sz);
}

void HeadingFilter::update(double z, double sz) {
  const double s = p_oo + sz * sz;
  const double k_o = p_oo / s, k_b = p_ob / s;
  const double v = innovation(z);
  o = wrap_pi(o + k_o * v);
  b += k_b * v;
  const double poo = (1 - k_o) * p_oo;
  const double pob = (1 - k_o) * p_ob;
  const double pbb = p_bb - k_b * p_ob;
  p_oo = poo;
  p_ob = pob;
  p_bb = pbb;
}

double HeadingFilter::sigma_offset() const {
  return std::sqrt(std::max(p_oo, 0.0));
}

}  // namespace traverse
