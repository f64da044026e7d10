#pragma once
// Magnetic disturbances (seed §4.1). The Earth's field is constant over the area a pedestrian
// covers, so a field whose strength varies betrays a disturbance: the RMS of the field
// magnitude about its mean over the last three steps is compared to a threshold. A varying
// strength is sufficient but not necessary (a source can turn the field without changing its
// strength), so two more witnesses count: the variation of the dip angle over the same steps,
// and the comparison of compass and gyroscope turn rates (the heading filter's innovation, given
// by the caller). Past a threshold the compass is not used until the field is stable again.
//
// The thresholds. The seed's "3 mT" cannot be meant literally (the Earth's field is ~0.05 mT);
// we read it as 3 µT. Indoors the field's strength itself is not the World Magnetic Model's
// (steel structures give anything from 20 to 60 µT), so its stability is tested, not its value:
// an RMS about the mean above 3 µT over three steps. A 3 µT source at the worst angle turns a
// horizontal field of ~20 µT by ~9°; smaller, slower perturbations are caught by the gyroscope
// comparison or averaged out by the heading filter, which weighs one step's compass at only 15°.
// The dip is tested alike (5° RMS: the attitude from gravity on a walking person is good to a
// few degrees). On the IPIN 2023 recordings (a museum of heavy machinery) the result hardly
// moves for strength thresholds from 3 to 8 µT; dip thresholds below 4° or above 7° do worse.
#include <array>

namespace traverse::engine {

struct DisturbanceSettings {
  double magnitude_rms_ut = 3.0;
  double dip_rms_deg = 5.0;
  int window_steps = 3;            // the seed's "during three steps"
  int clean_steps_to_recover = 2;  // stable again for this many steps before trusting
};

// What the magnetometer saw during one step: sums so that windows combine exactly.
struct StepMagnetics {
  int samples = 0;
  double sum_magnitude = 0, sum_sq_magnitude = 0;  // µT, µT²
  double sum_dip = 0, sum_sq_dip = 0;              // °, °²
  void add(double magnitude_ut, double dip_deg);
};

struct DisturbanceDetector {
  DisturbanceSettings settings;
  bool disturbed = false;
  bool field_disturbed = false;  // the last decision's field tests alone (strength, dip)
  double last_magnitude_rms_ut = 0, last_dip_rms_deg = 0;

  // Decides one step; `rate_disagrees` is the compass–gyroscope comparison.
  bool update(const StepMagnetics& m, bool rate_disagrees);
  // Forgets the disturbed state (the window's statistics stay).
  void clear() {
    disturbed = false;
    clean_run_ = 0;
  }

 private:
  std::array<StepMagnetics, 8> window_{};
  int count_ = 0, next_ = 0, clean_run_ = 0;
};

}  // namespace traverse::engine
