#include "engine/disturbance.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::engine {

void StepMagnetics::add(double magnitude_ut, double dip_deg) {
  ++samples;
  sum_magnitude += magnitude_ut;
  sum_sq_magnitude += magnitude_ut * magnitude_ut;
  sum_dip += dip_deg;
  sum_sq_dip += dip_deg * dip_deg;
}

namespace {
double rms_about_mean(double sum, double sum_sq, int n) {
  if (n < 2) return 0;
  const double mean = sum / n;
  return std::sqrt(std::max(sum_sq / n - mean * mean, 0.0));
}
}  // namespace

bool DisturbanceDetector::update(const StepMagnetics& m, bool rate_disagrees) {
  const int w = std::clamp(settings.window_steps, 1, static_cast<int>(window_.size()));
  window_[next_] = m;
  next_ = (next_ + 1) % w;
  count_ = std::min(count_ + 1, w);
  StepMagnetics all;
  for (int i = 0; i < count_; ++i) {
    all.samples += window_[i].samples;
    all.sum_magnitude += window_[i].sum_magnitude;
    all.sum_sq_magnitude += window_[i].sum_sq_magnitude;
    all.sum_dip += window_[i].sum_dip;
    all.sum_sq_dip += window_[i].sum_sq_dip;
  }
  last_magnitude_rms_ut = rms_about_mean(all.sum_magnitude, all.sum_sq_magnitude, all.samples);
  last_dip_rms_deg = rms_about_mean(all.sum_dip, all.sum_sq_dip, all.samples);
  field_disturbed =
      last_magnitude_rms_ut > settings.magnitude_rms_ut || last_dip_rms_deg > settings.dip_rms_deg;
  const bool bad = rate_disagrees || field_disturbed;
  if (bad) {
    disturbed = true;
    clean_run_ = 0;
  } else if (disturbed && ++clean_run_ >= settings.clean_steps_to_recover) {
    disturbed = false;
  }
  return disturbed;
}

}  // namespace traverse::engine
