#include "engine/motion_gate.hpp"

#include <cmath>

namespace traverse::engine {

MotionType MotionGate::update(MotionType classified, double confidence, double rms,
                              const std::optional<VerticalEvidence>& barometer) {
  const auto& s = settings;
  MotionType believed = MotionType::forward;
  const bool stairs = classified == MotionType::stairs_up || classified == MotionType::stairs_down;
  if (barometer && barometer->on_stairs && classified != MotionType::standing &&
      classified != MotionType::turning) {
    believed = barometer->rise_m >= 0 ? MotionType::stairs_up : MotionType::stairs_down;
  } else if (barometer && stairs) {
    const double v =
        classified == MotionType::stairs_up ? barometer->rate_mps : -barometer->rate_mps;
    if (v >= s.stairs_rate_mps) believed = classified;
  } else if (classified == MotionType::standing) {
    believed = classified;  // no acceleration to speak of: the classifier's own threshold
  } else if (classified != MotionType::forward && walking_rms > 0 && std::isfinite(rms)) {
    const double relative = rms / walking_rms;
    if (classified == MotionType::turning) {
      if (relative < s.turning_relative_rms) believed = classified;
    } else if (confidence >= s.min_confidence && relative <= s.max_relative_rms) {
      believed = classified;
    }
  }
  if (believed == MotionType::forward && std::isfinite(rms) && rms > 0) {
    walking_rms = walking_rms > 0 ? walking_rms + (rms - walking_rms) / s.memory_steps : rms;
  }
  return believed;
}

}  // namespace traverse::engine
