#include "engine/step_detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace traverse::engine {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("StepDetectorSettings: " + what);
}

}  // namespace

void StepDetector::LowPass::design(double cutoff_hz, double rate_hz) {
  // Butterworth (Q = 1/√2) with the cutoff pre-warped for the bilinear transform.
  const double k = std::tan(std::numbers::pi * cutoff_hz / rate_hz);
  const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * k + k * k);
  b0 = k * k * norm;
  b1 = 2.0 * b0;
  b2 = b0;
  a1 = 2.0 * (k * k - 1.0) * norm;
  a2 = (1.0 - std::numbers::sqrt2 * k + k * k) * norm;
}

void StepDetector::LowPass::reset(double x) {
  // Unit DC gain: the output equals x; z1, z2 are what the transposed form holds then.
  z1 = x - b0 * x;
  z2 = b2 * x - a2 * x;
}

double StepDetector::LowPass::update(double x) {
  const double y = b0 * x + z1;
  z1 = b1 * x - a1 * y + z2;
  z2 = b2 * x - a2 * y;
  return y;
}

StepDetector::StepDetector(StepDetectorSettings s) : settings_(s) {
  require(s.rate_hz >= 20.0 && s.rate_hz <= 1000.0,
          "rate_hz must be in [20, 1000], found " + std::to_string(s.rate_hz));
  require(s.lowpass_hz > 0.0 && s.lowpass_hz < 0.45 * s.rate_hz,
          "lowpass_hz must be in (0, 0.45 rate_hz), found " + std::to_string(s.lowpass_hz));
  require(s.min_amplitude_mps2 > 0.0,
          "min_amplitude_mps2 must be > 0, found " + std::to_string(s.min_amplitude_mps2));
  require(s.amplitude_ratio >= 0.0 && s.amplitude_ratio < 1.0,
          "amplitude_ratio must be in [0, 1), found " + std::to_string(s.amplitude_ratio));
  require(s.amplitude_tau_steps >= 1.0,
          "amplitude_tau_steps must be >= 1, found " + std::to_string(s.amplitude_tau_steps));
  require(s.weak_step_share > 0.0 && s.weak_step_share <= 1.0,
          "weak_step_share must be in (0, 1], found " + std::to_string(s.weak_step_share));
  require(s.min_interval_s > 0.0 && s.max_interval_s > 2.0 * s.min_interval_s,
          "need 0 < min_interval_s < max_interval_s / 2, found " +
              std::to_string(s.min_interval_s) + " and " + std::to_string(s.max_interval_s));
  require(s.interval_tolerance > 0.0 && s.interval_tolerance < 2.0,
          "interval_tolerance must be in (0, 2), found " + std::to_string(s.interval_tolerance));
  require(s.confirm_steps >= 2 && s.confirm_steps <= static_cast<int>(kMaxPending),
          "confirm_steps must be in [2, 8], found " + std::to_string(s.confirm_steps));
  require(s.amplitude_memory_s > 0.0,
          "amplitude_memory_s must be > 0, found " + std::to_string(s.amplitude_memory_s));
  require(s.max_gap_s > 0.0, "max_gap_s must be > 0, found " + std::to_string(s.max_gap_s));
  dt_ = 1.0 / s.rate_hz;
  lowpass_.design(s.lowpass_hz, s.rate_hz);
  delay_s_ = std::numbers::sqrt2 / (2.0 * std::numbers::pi * s.lowpass_hz);
}

void StepDetector::restart(double t, double magnitude) {
  last_t_ = t;
  last_magnitude_ = magnitude;
  lowpass_.reset(magnitude);
  next_grid_t_ = t;
  seeking_peak_ = true;
  extreme_ = magnitude;
  extreme_t_ = t;
  // The level at the start stands for the valley before the first peak, so the first step of a
  // walk that starts from standing still has an amplitude.
  last_valley_ = magnitude;
  have_valley_ = true;
}

void StepDetector::update(double t, double ax, double ay, double az) {
  const double magnitude = std::sqrt(ax * ax + ay * ay + az * az);
  if (!std::isfinite(t) || !std::isfinite(magnitude)) return;  // the caller validates; be safe
  if (!started_ || t - last_t_ > settings_.max_gap_s) {
    if (started_) end_walk();
    started_ = true;
    restart(t, magnitude);
  } else if (t <= last_t_) {
    return;
  }
  // Linear interpolation of the magnitude onto the fixed grid.
  while (next_grid_t_ <= t) {
    const double span = t - last_t_;
    const double w = span > 0.0 ? (next_grid_t_ - last_t_) / span : 1.0;
    sample(next_grid_t_, last_magnitude_ + w * (magnitude - last_magnitude_));
    next_grid_t_ += dt_;
  }
  last_t_ = t;
  last_magnitude_ = magnitude;
}

double StepDetector::threshold(double now) const {
  // After a walk the memory of its steps fades instead of vanishing: handling the phone right
  // after stopping is much weaker than the steps were.
  const double fade =
      walking_ ? 1.0 : std::exp(-std::max(0.0, now - last_step_t_) / settings_.amplitude_memory_s);
  return std::max(settings_.min_amplitude_mps2,
                  settings_.amplitude_ratio * recent_amplitude_ * fade);
}

bool StepDetector::in_rhythm(double t) const {
  if (!walking_ || have_held_ || !(last_interval_ > 0)) return false;
  return std::abs(t - last_step_t_ - last_interval_) <=
         settings_.interval_tolerance * last_interval_;
}

void StepDetector::sample(double t, double value) {
  const double y = lowpass_.update(value);
  const double now = t - delay_s_;
  const double h = 0.5 * threshold(now);
  if (seeking_peak_) {
    if (y > extreme_) {
      extreme_ = y;
      extreme_t_ = now;
    } else if (extreme_ - y >= h) {
      const Peak p{extreme_t_, extreme_ - last_valley_};
      if (have_valley_ &&
          (p.amplitude >= threshold(p.t) ||
           (in_rhythm(p.t) && p.amplitude >= settings_.weak_step_share * threshold(p.t))))
        on_candidate(p);
      seeking_peak_ = false;
      extreme_ = y;
      extreme_t_ = now;
    }
  } else {
    if (y < extreme_) {
      extreme_ = y;
      extreme_t_ = now;
    } else if (y - extreme_ >= h) {
      last_valley_ = extreme_;
      have_valley_ = true;
      seeking_peak_ = true;
      extreme_ = y;
      extreme_t_ = now;
    }
  }

  // Decide the held candidate once nothing closer than the merge window can replace it.
  if (walking_ && have_held_) {
    if (now - held_.t >= settings_.min_interval_s) {
      have_held_ = false;
      emit(held_, last_step_t_);
    }
  }
  if (walking_ && !have_held_ && now - last_step_t_ > settings_.max_interval_s) end_walk();
}

void StepDetector::on_candidate(Peak p) {
  if (walking_) {
    // A late-confirmed echo of the step just decided.
    if (!have_held_ && p.t - last_step_t_ < settings_.min_interval_s) return;
    if (have_held_) {
      // Two candidates inside one merge window: one foot strike seen twice; keep the stronger.
      if (p.amplitude > held_.amplitude) held_ = p;
      return;
    }
    if (p.t - last_step_t_ > settings_.max_interval_s) {
      end_walk();
    } else {
      held_ = p;
      have_held_ = true;
      return;
    }
  }

  // Not walking: collect a rhythm.
  if (n_pending_ > 0) {
    Peak& last = pending_[n_pending_ - 1];
    const double interval = p.t - last.t;
    if (interval < settings_.min_interval_s) {
      if (p.amplitude > last.amplitude) last = p;
      return;
    }
    if (interval > settings_.max_interval_s) {
      n_pending_ = 0;
    } else if (n_pending_ >= 2) {
      const double previous = last.t - pending_[n_pending_ - 2].t;
      if (std::abs(interval - previous) >
          settings_.interval_tolerance * 0.5 * (interval + previous)) {
        pending_[0] = last;
        n_pending_ = 1;
      }
    }
  }
  if (n_pending_ == kMaxPending) {
    std::move(pending_.begin() + 1, pending_.end(), pending_.begin());
    --n_pending_;
  }
  pending_[n_pending_++] = p;

  if (n_pending_ >= static_cast<std::size_t>(settings_.confirm_steps)) {
    walking_ = true;
    // A new walk is measured by its own steps: the memory of what came before (another
    // walker's pace, or a calibration gesture whose swings are ten times a step) would set the
    // bar for this one's steps above them, and the walk would break up at its first weak step.
    double sum = 0;
    for (std::size_t i = 0; i < n_pending_; ++i) sum += pending_[i].amplitude;
    recent_amplitude_ = sum / static_cast<double>(n_pending_);
    const double first_interval = pending_[1].t - pending_[0].t;
    for (std::size_t i = 0; i + 1 < n_pending_; ++i)
      emit(pending_[i], i == 0 ? pending_[0].t - first_interval : pending_[i - 1].t);
    held_ = pending_[n_pending_ - 1];
    have_held_ = true;
    n_pending_ = 0;
  }
}

void StepDetector::emit(const Peak& p, double t_start) {
  const double interval = p.t - t_start;
  decided_.push_back({p.t, t_start, 1.0 / interval, p.amplitude});
  const double alpha = 1.0 / settings_.amplitude_tau_steps;
  recent_amplitude_ = recent_amplitude_ > 0.0
                          ? recent_amplitude_ + alpha * (p.amplitude - recent_amplitude_)
                          : p.amplitude;
  last_step_t_ = p.t;
  last_interval_ = interval;
}

void StepDetector::end_walk() {
  if (walking_ && have_held_) emit(held_, last_step_t_);
  have_held_ = false;
  walking_ = false;
  n_pending_ = 0;
}

void StepDetector::finish() {
  end_walk();
}

std::vector<StepEvent> StepDetector::take_steps() {
  std::vector<StepEvent> out;
  out.swap(decided_);
  return out;
}

}  // namespace traverse::engine
