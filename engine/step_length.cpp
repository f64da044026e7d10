#include "engine/step_length.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace traverse::engine {

namespace {

// Published anthropometric and gait ratios the defaults rest on:
//  - hip (greater trochanter) height ≈ 0.530 × stature (Drillis & Contini, in Winter's
//    "Biomechanics and Motor Control of Human Movement"), used as the leg length;
//  - step length ≈ 0.415 × height at the usual free-walking cadence, ≈ 1.8 Hz (the seed's
//    Table 2 finds 1.78–1.85 Hz for free walks);
//  - across slow (≈ 1.5 Hz, ≈ 0.95 m/s) to fast (≈ 2.2 Hz, ≈ 1.9 m/s) walking the step grows by
//    about 0.19 × height per Hz.
constexpr double kLegPerHeight = 0.53;
constexpr double kStepPerHeightAtNormal = 0.415;
constexpr double kNormalFrequencyHz = 1.8;
constexpr double kSlopePerHeight = 0.19;  // 1/Hz
constexpr double kDefaultHeightM = 1.75;

// Table 1 (15 people): mean σ of the step length 9.9 cm slow, 5.1 cm normal, 3.7 cm fast. Taking
// slow/normal/fast as 1.4/1.8/2.2 Hz, log σ against log f has slope −2.2, so σ_d ∝ 1/f² fits
// (9.2, 5.6, 3.7 cm) where the seed's "variance ∝ 1/f" (σ_d ∝ f^−½) cannot: it would make slow
// steps only 1.25× as scattered as fast ones instead of 2.7×. Least squares in log gives k:
constexpr double kSigmaK = 0.18;  // m·Hz²

constexpr double kMinFrequencyHz = 0.5, kMaxFrequencyHz = 3.5;
constexpr double kMinLengthM = 0.1, kMaxLengthM = 1.5;

}  // namespace

StepModel seed_step_model(double height_m, double leg_length_m) {
  auto check = [](const char* name, double v, double lo, double hi) {
    if (std::isnan(v) || (v >= lo && v <= hi)) return;
    char message[128];
    std::snprintf(message, sizeof message, "subject %s must be in [%g, %g] m, found %g", name, lo,
                  hi, v);
    throw std::invalid_argument(message);
  };
  check("height_m", height_m, kMinHeightM, kMaxHeightM);
  check("leg_length_m", leg_length_m, kMinLegLengthM, kMaxLegLengthM);
  const double leg = !std::isnan(leg_length_m) ? leg_length_m
                     : !std::isnan(height_m)   ? kLegPerHeight * height_m
                                               : kLegPerHeight * kDefaultHeightM;
  // The height ratios above, expressed per metre of leg.
  const double slope_per_leg = kSlopePerHeight / kLegPerHeight;
  const double intercept_per_leg =
      (kStepPerHeightAtNormal - kSlopePerHeight * kNormalFrequencyHz) / kLegPerHeight;
  return {intercept_per_leg * leg, slope_per_leg * leg, kSigmaK};
}

StepLength step_length(const StepModel& m, double frequency_hz) {
  if (!std::isfinite(frequency_hz))
    throw std::invalid_argument("step frequency_hz must be finite, found " +
                                std::to_string(frequency_hz));
  const double f = std::clamp(frequency_hz, kMinFrequencyHz, kMaxFrequencyHz);
  const double length = std::clamp(m.a_m + m.b_m_per_hz * f, kMinLengthM, kMaxLengthM);
  return {length, m.sigma_k / (f * f)};
}

}  // namespace traverse::engine
