#include "engine/disturbance.hpp"

#include <algorithm>
#include <cmath>

namespace traverse {

bool DisturbanceDetector::update(const StepMagnetics& m, bool rate_disagrees) {
  const int w = std::clamp(settings.window_steps, 1, static_cast<int>(window_.size()));
  window_[next_] = m;
  next_ = (next_ + 1) % w;
  count_ = std::min(count_ + 1, w);
  double ss = 0;
  int n = 0;
  for (int i = 0; i < count_; ++i) {
    ss += window_[i].sum_sq_dev;
    n += window_[i].samples;
  }
  last_rms_ut = n > 0 ? std::sqrt(ss / n) : 0;
  bool bad = rate_disagrees;
  if (reference_ut > 0 && n > 0) bad = bad || last_rms_ut > settings.magnitude_rms_fraction * reference_ut;
  if (dip_known && m.samples > 0)
    bad = bad || std::abs(m.mean_dip_deg - reference_dip_deg) > settings.dip_deg;
  if (bad) {
    disturbed = true;
    clean_run_ = 0;
  } else if (disturbed && ++clean_run_ >= settings.clean_steps_to_recover) {
    disturbed = false;
  }
  return disturbed;
}

}  // namespace traverse
