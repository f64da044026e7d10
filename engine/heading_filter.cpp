#include "engine/heading_filter.hpp"

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "engine/angle.hpp"

namespace traverse::engine {

namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3d = Eigen::Vector3d;

Mat3 covariance(const HeadingFilter& f) {
  Mat3 p;
  p << f.p_oo, f.p_ob, f.p_oc, f.p_ob, f.p_bb, f.p_bc, f.p_oc, f.p_bc, f.p_cc;
  return p;
}

void set_covariance(HeadingFilter& f, const Mat3& p) {
  f.p_oo = p(0, 0);
  f.p_ob = 0.5 * (p(0, 1) + p(1, 0));
  f.p_bb = p(1, 1);
  f.p_oc = 0.5 * (p(0, 2) + p(2, 0));
  f.p_bc = 0.5 * (p(1, 2) + p(2, 1));
  f.p_cc = p(2, 2);
}

// One scalar measurement z = h·(o, b, c) + v, v ~ N(0, r), with innovation `v` already wrapped.
void scalar_update(HeadingFilter& f, const Vec3d& h, double v, double r) {
  const Mat3 p = covariance(f);
  const Vec3d ph = p * h;
  const double s = h.dot(ph) + r;
  const Vec3d k = ph / s;
  f.o = wrap_pi(f.o + k(0) * v);
  f.b += k(1) * v;
  f.c += k(2) * v;
  // Joseph form: stays symmetric and positive where the gain is large.
  const Mat3 a = Mat3::Identity() - k * h.transpose();
  set_covariance(f, a * p * a.transpose() + r * k * k.transpose());
}
}  // namespace

void HeadingFilter::initialise(double offset_rad, double sigma_rad, bool bias_known) {
  o = offset_rad;
  b = 0;
  c = 0;
  const double sb =
      (bias_known ? settings.initial_bias_sigma_deg_s : settings.unknown_bias_sigma_deg_s) * kDeg;
  const double sc = settings.compass_error_sigma_deg * kDeg;
  // o = z − c − v: the first residual leaves o as uncertain as c and v together, and tied to c.
  p_oo = sigma_rad * sigma_rad + sc * sc;
  p_ob = 0;
  p_bb = sb * sb;
  p_oc = -sc * sc;
  p_bc = 0;
  p_cc = sc * sc;
  initialised = true;
}

void HeadingFilter::add_compass_error(double sigma_c_rad) {
  settings.compass_error_sigma_deg = sigma_c_rad / kDeg;
  if (!initialised) return;
  c = 0;
  p_oc = p_bc = 0;
  p_cc = sigma_c_rad * sigma_c_rad;
}

double HeadingFilter::compass_error_decay(double walked_m) const {
  if (settings.compass_error_sigma_deg <= 0 || walked_m <= 0) return 1.0;
  return std::exp(-walked_m / settings.compass_error_length_m);
}

void HeadingFilter::predict(double dt, double walked_m) {
  if (!initialised || dt <= 0) return;
  // x' = F x with F = [[1, −dt, 0], [0, 1, 0], [0, 0, φ]]
  const double arw = settings.angle_random_walk_deg_sqrt_s * kDeg;
  const double brw = settings.bias_random_walk_deg_s_sqrt_s * kDeg;
  const double sc = settings.compass_error_sigma_deg * kDeg;
  const double phi = compass_error_decay(walked_m);
  o -= b * dt;
  c *= phi;
  Mat3 f = Mat3::Identity();
  f(0, 1) = -dt;
  f(2, 2) = phi;
  Mat3 q = Mat3::Zero();
  q(0, 0) = arw * arw * dt + brw * brw * dt * dt * dt / 3;
  q(0, 1) = q(1, 0) = -brw * brw * dt * dt / 2;
  q(1, 1) = brw * brw * dt;
  q(2, 2) = sc * sc * (1 - phi * phi);
  set_covariance(*this, f * covariance(*this) * f.transpose() + q);
}

double HeadingFilter::innovation(double z) const {
  return wrap_pi(z - o - c);
}

double HeadingFilter::innovation_sigma(double sz) const {
  return std::sqrt(std::max(p_oo + 2 * p_oc + p_cc, 0.0) + sz * sz);
}

void HeadingFilter::update(double z, double sz) {
  scalar_update(*this, Vec3d(1, 0, 1), innovation(z), sz * sz);
}

void HeadingFilter::update_offset(double z, double sz) {
  scalar_update(*this, Vec3d(1, 0, 0), wrap_pi(z - o), sz * sz);
}

void HeadingFilter::save(double& o_out, double& b_out, double& c_out, double (&p)[6]) const {
  o_out = o;
  b_out = b;
  c_out = c;
  p[0] = p_oo;
  p[1] = p_ob;
  p[2] = p_bb;
  p[3] = p_oc;
  p[4] = p_bc;
  p[5] = p_cc;
}

double HeadingFilter::sigma_offset() const {
  return std::sqrt(std::max(p_oo, 0.0));
}

}  // namespace traverse::engine
