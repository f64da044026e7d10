#include "engine/gyro_bias.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::engine {

namespace {

double squared(double d) {
  return d * d;
}
double squared(const Vec3& d) {
  return dot(d, d);
}

// One sample into a mean and variance smoothed over tau_s. The first sample starts the mean,
// with the variance at (2σ)²: stillness is shown by the samples that follow, not assumed.
template <class V>
void smooth(bool& seen, V& mean, double& var, const V& x, double dt, double tau_s, double sigma) {
  if (!seen) {
    seen = true;
    mean = x;
    var = sigma * sigma * 4;
    return;
  }
  const double k = dt / (tau_s + dt);
  const V d = x - mean;
  mean = mean + k * d;
  var += k * (squared(d) - var);
}

}  // namespace

void StillDetector::update_accel(double t, Vec3 f) {
  const double m = norm(f);
  const double dt = std::clamp(t - t_accel, 0.0, 0.5);
  t_accel = t;
  smooth(accel_seen, accel_mean, accel_var, m, dt, settings.tau_s, settings.accel_sigma_mps2);
  judge(t);
}

void StillDetector::update_gyro(double t, Vec3 w) {
  const double dt = std::clamp(t - t_gyro, 0.0, 0.5);
  t_gyro = t;
  smooth(gyro_seen, gyro_mean, gyro_var, w, dt, settings.tau_s, settings.gyro_sigma_rad_s);
  judge(t);
}

void StillDetector::judge(double t) {
  const double sa = settings.accel_sigma_mps2, sg = settings.gyro_sigma_rad_s;
  bool at_rest = accel_seen && accel_var < sa * sa;
  if (gyro_seen)
    at_rest = at_rest && gyro_var < sg * sg && norm(gyro_mean) < settings.gyro_max_rad_s;
  if (!at_rest) {
    still_since = -1;
  } else if (still_since < 0) {
    still_since = t;
  }
}

void GyroBias::set_stored(Vec3 b) {
  bias = b;
  known = true;
  from_stored = true;
}

void GyroBias::update(double t, Vec3 w, bool still) {
  if (still) {
    if (count_ == 0) t_first_ = t;
    sum_ = sum_ + w;
    ++count_;
    t_last_ = t;
  } else if (count_ > 0) {
    close_period();
  }
  // A long still period keeps refining as it goes, so a session that ends standing still (or
  // is live) does not wait for the walker to move again.
  if (count_ > 0 && t_last_ - t_first_ >= 4 * settings.min_still_s) close_period();
}

void GyroBias::close_period() {
  const double duration = t_last_ - t_first_;
  if (duration >= settings.min_still_s && count_ > 0) {
    const Vec3 mean = sum_ / count_;
    const double r = (settings.sway_rad / duration) * (settings.sway_rad / duration);
    if (!known || from_stored) {
      bias = mean;
      var_ = r;
    } else {
      const double wander = settings.bias_walk_rad_s_sqrt_s;
      var_ += wander * wander * std::max(0.0, t_last_ - t_estimate_);
      const double k = var_ / (var_ + r);
      bias = (1 - k) * bias + k * mean;
      var_ *= 1 - k;
    }
    t_estimate_ = t_last_;
    known = true;
    from_stored = false;
    ++still_periods;
    still_time_s += duration;
  }
  sum_ = {};
  count_ = 0;
}

}  // namespace traverse::engine
