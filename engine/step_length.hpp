#pragma once
// The seed's step-length model (§2, "the occurrential approach"): at a given frequency a person's
// step length is constant, linear in the step frequency and proportional to the leg length (or,
// failing that, the height); the natural scatter of single steps shrinks as the frequency rises.
//
//   d(f) = a + b·f              a, b ∝ leg length (per person, later refined with GPS, §5)
//   σ_d(f) = sigma_k / f²       fitted to Table 1 (see step_length.cpp)

#include <string_view>

namespace traverse::engine {

struct StepModel {
  double a_m = 0;         // length at zero frequency (intercept), m
  double b_m_per_hz = 0;  // growth of the length with the frequency, m/Hz
  double sigma_k = 0;     // scatter of single steps: σ_d = sigma_k / f², m·Hz²
};

// Where a walk's step model came from: the seed's for the walker's size (shorter steps for a
// phone held in the hand and read while walking), the subject's learnt one, or either adapted
// to GNSS during the walk.
enum class StepModelSource { seeded, seeded_reading_posture, subject, adapted_to_gnss };

// The words of the trajectory summary's step_model.source.
constexpr std::string_view to_string(StepModelSource s) {
  switch (s) {
    case StepModelSource::seeded:
      return "seeded";
    case StepModelSource::seeded_reading_posture:
      return "seeded (hand-held: reading posture)";
    case StepModelSource::subject:
      return "subject";
    case StepModelSource::adapted_to_gnss:
      return "adapted to GNSS";
  }
  return "seeded";
}

// The sizes of a walker the model is made for (the leg is about 0.53 of the height). Every reader
// of a height or leg length (session files, the CLI, the server's parameters and subjects) checks
// these, so that a size accepted at upload is one the model takes.
inline constexpr double kMinHeightM = 0.5, kMaxHeightM = 2.5;
inline constexpr double kMinLegLengthM = 0.25, kMaxLegLengthM = 1.4;

// The default model for a person; NaN means unknown. The leg length is preferred when both are
// present; with neither, an adult of 1.75 m. Throws std::invalid_argument for sizes outside the
// ranges above.
StepModel seed_step_model(double height_m, double leg_length_m);

struct StepLength {
  double length_m = 0;
  double sigma_m = 0;
};

// The length of one step at `frequency_hz`, clamped to a plausible gait: f to [0.5, 3.5] Hz,
// the length to [0.1, 1.5] m. Throws std::invalid_argument for a non-finite frequency.
StepLength step_length(const StepModel& m, double frequency_hz);

}  // namespace traverse::engine
