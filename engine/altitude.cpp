#include "engine/altitude.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace traverse::engine {

double pressure_altitude_m(double p_hpa, double p0_hpa) {
  return 44330.8 * (1 - std::pow(p_hpa / p0_hpa, 0.190263));
}

std::string_view to_string(VerticalMode m) {
  switch (m) {
    case VerticalMode::level:
      return "level";
    case VerticalMode::slope:
      return "slope";
    case VerticalMode::stairs:
      return "stairs";
    case VerticalMode::elevator:
      return "elevator";
  }
  return "level";
}

void BaroTrack::initialise(double h0, double var_h) {
  h = h0;
  v = 0;
  p_hh = var_h;
  p_hv = 0;
  p_vv = 0.01;
}

void BaroTrack::update(double dt, double z, double accel_psd, double sigma_z) {
  // Predict with white acceleration noise, then measure the altitude.
  const double q = accel_psd;
  h += v * dt;
  const double hh = p_hh + dt * (2 * p_hv + dt * p_vv) + q * dt * dt * dt / 3;
  const double hv = p_hv + dt * p_vv + q * dt * dt / 2;
  const double vv = p_vv + q * dt;
  const double s = hh + sigma_z * sigma_z;
  const double k_h = hh / s, k_v = hv / s;
  const double y = z - h;
  h += k_h * y;
  v += k_v * y;
  p_hh = (1 - k_h) * hh;
  p_hv = (1 - k_h) * hv;
  p_vv = vv - k_v * hv;
}

namespace {
double sign(double x) {
  return x < 0 ? -1.0 : 1.0;
}
double follow(double dt, double tau) {
  return 1 - std::exp(-dt / tau);
}
}  // namespace

void AltitudeFilter::update_pressure(double t, double hpa) {
  const AltitudeSettings& s = settings;
  if (!std::isfinite(t) || !std::isfinite(hpa) || hpa < 300 || hpa > 1100) return;
  if (seen_ && t <= t_pressure_) return;
  if (!seen_) {
    seen_ = true;
    p0_ = hpa;
    t0_ = t;
  }
  const double z_abs = pressure_altitude_m(hpa, p0_);
  if (!started_) {
    // The start level: the mean of the first samples.
    t_pressure_ = t;
    start_sum_ += z_abs;
    ++start_count_;
    if (t - t0_ < s.start_window_s) return;
    origin_ = start_sum_ / start_count_;
    const double var0 = s.sigma_z_m * s.sigma_z_m / start_count_;
    slow_.initialise(0, var0);
    fast_.initialise(0, var0);
    started_ = true;
    return;
  }
  const double z = z_abs - origin_;
  const double dt = std::min(t - t_pressure_, 5.0);
  t_pressure_ = t;
  slow_.update(dt, z, s.accel_psd_slow, s.sigma_z_m);
  fast_.update(dt, z, s.accel_psd_fast, s.sigma_z_m);
  v_smooth_ += follow(dt, s.tau_rate_s) * (slow_.v - v_smooth_);

  track_ride(t, z);
  const bool standing = !t_step_ || t - *t_step_ >= s.quiet_s;
  if (riding_) {
    model_ += follow(dt, s.tau_slope_s) * (fast_.h - bias_ - model_);
  } else if (standing) {
    // Standing, the altitude does not change: what the barometer does is weather, up to its
    // rate. (Walking, a change is taken as ground: a gentle hill climbs faster than weather.)
    mode_ = VerticalMode::level;
    const double limit = s.drift_max_mps * dt;
    bias_ += std::clamp(slow_.h - bias_ - model_, -limit, limit);
  }
  history_.push_back({t, slow_.h - bias_, slow_.v, v_smooth_, fast_.h - bias_, fast_.v});
  while (history_.size() > 2 && history_.front().t < t - s.history_s) history_.pop_front();
}

void AltitudeFilter::track_ride(double t, double z) {
  const AltitudeSettings& s = settings;
  const bool quiet = !t_step_ || t - *t_step_ >= s.quiet_s;
  if (!riding_) {
    if (quiet && std::abs(fast_.v) >= s.ride_enter_mps) {
      if (!fast_since_) {
        fast_since_ = t;
        ride_t_start_ = t;
        ride_model_start_ = model_;
      }
      if (t - *fast_since_ >= s.ride_sustain_s) {
        riding_ = true;
        rest_since_.reset();
        last_ride_start_ = ride_t_start_;
        last_ride_end_ = INFINITY;
      }
    } else {
      fast_since_.reset();
    }
    return;
  }
  if (std::abs(fast_.v) >= s.ride_exit_mps) {
    rest_since_.reset();
    return;
  }
  if (!rest_since_) {
    rest_since_ = t;
    rest_sum_ = 0;
    rest_count_ = 0;
  }
  rest_sum_ += z;
  ++rest_count_;
  if (t - *rest_since_ < s.ride_exit_s) return;
  // At rest again: the mean of the resting samples is the new level, free of the tracks' lag
  // and overshoot; both tracks restart from it.
  const double level = rest_sum_ / rest_count_;
  const double var = s.sigma_z_m * s.sigma_z_m / rest_count_;
  slow_.initialise(level, var);
  fast_.initialise(level, var);
  v_smooth_ = 0;
  model_ = level - bias_;
  const double height = model_ - ride_model_start_;
  if (std::abs(height) >= s.ride_min_height_m)
    rides_.push_back({ride_t_start_, *rest_since_, height});
  riding_ = false;
  ride_passed_ = true;
  last_ride_end_ = *rest_since_;
  fast_since_.reset();
  beyond_steps_ = 0;
  // A completed ride is sustained by construction: the floor follows at once.
  if (floor_ && start_floor_) {
    floor_ = *start_floor_ + static_cast<int>(std::lround(model_ / s.storey_m));
    beyond_floor_since_.reset();
  }
}

bool AltitudeFilter::riding_at(double t) const {
  return riding_ ? t >= last_ride_start_ : (t >= last_ride_start_ && t <= last_ride_end_);
}

double AltitudeFilter::barometric_rate(double t) const {
  if (!started_ || history_.empty()) return 0;
  const double t_ahead = std::min(t + settings.lookahead_s, history_.from_back(0).t);
  return sample_at(std::max(t, t_ahead)).v_fast;
}

AltitudeFilter::Sample AltitudeFilter::sample_at(double t) const {
  // The newest sample at or before t; past the newest, extrapolated for at most a second.
  if (history_.empty()) return {t, -bias_, 0, 0, -bias_, 0};
  const Sample& newest = history_.from_back(0);
  if (t >= newest.t) {
    const double dt = std::min(t - newest.t, 1.0);
    return {t,
            newest.h + newest.v * dt,
            newest.v,
            newest.v_smooth,
            newest.h_fast + newest.v_fast * dt,
            newest.v_fast};
  }
  std::size_t i = 0;
  while (i + 1 < history_.size() && history_.from_back(i).t > t) ++i;
  return history_.from_back(i);
}

StepAltitude AltitudeFilter::on_step(double t, double length_m) {
  const AltitudeSettings& s = settings;
  const double dts = t_step_ ? std::clamp(t - *t_step_, 0.3, 2.0) : 0.6;
  StepAltitude out;
  if (started_ && riding_at(t)) {
    // Inside a ride: the caller should not count this step; nothing changes.
    out.mode = VerticalMode::elevator;
  } else if (started_) {
    const Sample b = sample_at(t);
    // The fast track lags about a second: read it after the step when the samples are there.
    const double t_ahead =
        history_.empty() ? t : std::min(t + s.lookahead_s, history_.from_back(0).t);
    const Sample ahead = sample_at(std::max(t, t_ahead));
    const double r = b.h - model_;
    const double rise = b.v * dts;
    const bool beyond = r * b.v_smooth > 0 && std::abs(r) >= s.level_band_m;
    beyond_steps_ = beyond ? beyond_steps_ + 1 : 0;
    const bool sustained = beyond_steps_ >= s.band_steps;
    const double up = sign(b.v);
    VerticalMode m = VerticalMode::level;
    if (ride_passed_) {
      m = VerticalMode::elevator;
    } else if (std::abs(rise) >= s.stairs_enter_rise_m && beyond) {
      m = VerticalMode::stairs;
    } else if (mode_ == VerticalMode::stairs && std::abs(rise) >= s.stairs_exit_rise_m &&
               up * ahead.v_fast * dts >= 0.5 * s.stairs_exit_rise_m &&
               up * (model_ + up * s.stair_rise_min_m - ahead.h_fast) <= s.stairs_lead_m) {
      // Still climbing: both tracks say so and the model does not lead the barometer.
      m = VerticalMode::stairs;
    } else if (std::abs(b.v_smooth) >= s.slope_enter_mps && sustained) {
      m = VerticalMode::slope;
    } else if (mode_ == VerticalMode::slope && std::abs(b.v_smooth) >= s.slope_exit_mps) {
      m = VerticalMode::slope;
    }
    switch (m) {
      case VerticalMode::stairs:
        // Progressive change as soon as detected: one normalised step height per step.
        out.rise_m = up * std::clamp(std::abs(rise), s.stair_rise_min_m, s.stair_rise_max_m);
        model_ += out.rise_m;
        model_ += s.stairs_gain * (b.h - model_);
        break;
      case VerticalMode::slope:
        out.rise_m = rise;
        model_ += follow(dts, s.tau_slope_s) * (b.h - model_);
        break;
      case VerticalMode::level:
        model_ += follow(dts, s.tau_level_s) * (b.h - model_);
        break;
      case VerticalMode::elevator:  // the ride moved the altitude, not this step
        break;
    }
    ride_passed_ = false;
    mode_ = m;
    out.mode = m;
  }
  t_step_ = t;
  if (length_m > 0) {
    const double max_ratio = std::sqrt(1 - s.min_horizontal_factor * s.min_horizontal_factor);
    const double ratio = std::min(std::abs(out.rise_m) / length_m, max_ratio);
    out.horizontal_factor = std::sqrt(1 - ratio * ratio);
  }
  update_floor(t);
  out.altitude_m = model_ + offset_;
  out.datum = referenced_ ? AltitudeDatum::ellipsoid : AltitudeDatum::start;
  out.floor = floor_;
  steps_.push_back({t, model_});
  while (steps_.size() > 2 && steps_.front().t < t - 3 * s.history_s) steps_.pop_front();
  return out;
}

void AltitudeFilter::update_floor(double t) {
  const AltitudeSettings& s = settings;
  if (!start_floor_) return;
  if (!floor_) floor_ = start_floor_;
  const double nominal = (*floor_ - *start_floor_) * s.storey_m;
  if (std::abs(model_ - nominal) <= s.floor_band * s.storey_m) {
    beyond_floor_since_.reset();
    return;
  }
  if (!beyond_floor_since_) beyond_floor_since_ = t;
  if (t - *beyond_floor_since_ < s.floor_hold_s) return;
  floor_ = *start_floor_ + static_cast<int>(std::lround(model_ / s.storey_m));
  beyond_floor_since_.reset();
}

std::vector<ElevatorRide> AltitudeFilter::take_rides() {
  std::vector<ElevatorRide> out;
  out.swap(rides_);
  return out;
}

void AltitudeFilter::set_start_floor(int floor) {
  start_floor_ = floor;
  floor_ = floor;
  beyond_floor_since_.reset();
}

void AltitudeFilter::set_reference(double t, double altitude_m) {
  // The model altitude at t: from the recent steps, else the latest.
  double model_at = model_;
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    const StepMark& mark = steps_.from_back(i);
    model_at = mark.model;
    if (mark.t <= t) break;
  }
  if (steps_.empty() || t >= steps_.from_back(0).t) model_at = model_;
  offset_ = altitude_m - model_at;
  referenced_ = true;
}

double AltitudeFilter::start_height_m() const {
  return referenced_ ? offset_ : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace traverse::engine
