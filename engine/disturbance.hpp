#pragma once
// Magnetic disturbances (seed §4.1). The Earth's field is constant over the area a pedestrian
// covers, so a change of its strength betrays a disturbance: the RMS of the field magnitude's
// deviation over the last three steps is compared to a threshold. A change of strength is
// sufficient but not necessary (a source can rotate the field without changing its strength), so
// two more witnesses count: the dip angle, and the comparison of compass and gyroscope turn rates
// (the heading filter's innovation). Past the threshold the compass is not used until the field
// is stable again.
//
// The threshold. The seed's "3 mT" cannot be meant literally (the Earth's field is ~0.05 mT); we
// set it relative to the local field strength F: magnitude RMS > 6 % of F (≈ 3 µT at 48 µT).
// Why: a perturbing field of that size, at the worst angle, turns the horizontal component
// (≈ 21 µT at 64° dip) by asin(3/21) ≈ 8°, about the compass's own accuracy on a walking person;
// after calibration the magnitude wanders by ~1 µT while walking in clean areas, so 3 µT leaves a
// margin against false alarms. The dip threshold (4°) follows the same reasoning.
#include <array>

namespace traverse {

struct DisturbanceSettings {
  double magnitude_rms_fraction = 0.06;  // of the reference field strength
  double dip_deg = 4.0;
  int window_steps = 3;            // the seed's "during three steps"
  int clean_steps_to_recover = 2;  // stable again for this many steps before trusting
};

// What the magnetometer saw during one step.
struct StepMagnetics {
  double sum_sq_dev = 0;  // Σ (|m| − F_ref)² over the step's samples (µT²)
  int samples = 0;
  double mean_dip_deg = 0;
};

struct DisturbanceDetector {
  DisturbanceSettings settings;
  double reference_ut = 0;  // F_ref: the calibrated sphere radius or the WMM strength
  double reference_dip_deg = 0;
  bool dip_known = false;
  bool disturbed = false;
  double last_rms_ut = 0;

  // Decides one step; `rate_disagrees` is the compass–gyroscope comparison.
  bool update(const StepMagnetics& m, bool rate_disagrees);

 private:
  std::array<StepMagnetics, 8> window_{};
  int count_ = 0, next_ = 0, clean_run_ = 0;
};

}  // namespace traverse
