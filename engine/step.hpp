#pragma once
// What the engine decides, one record per step.
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <string_view>

#include "engine/altitude.hpp"
#include "engine/motion_type.hpp"

namespace traverse::engine {

enum class AzimuthSource { compass, gyro, fused, held };
inline constexpr std::size_t kAzimuthSources = 4;
std::string_view to_string(AzimuthSource s);

struct Step {
  int index = 0;              // 0-based, in order of decision
  double t = 0;               // seconds on the input's clock (end of the step: the foot strike)
  double frequency_hz = 0;    // 1 / duration of this step
  double latency_s = 0;       // how long after its foot strike the step was decided (live)
  double length_m = 0;        // d_i
  double sigma_length_m = 0;  // σ_d
  double azimuth_deg = 0;     // α_i, true azimuth of walk (clockwise from true north)
  double sigma_azimuth_deg = 0;
  AzimuthSource azimuth_source = AzimuthSource::held;
  bool disturbed = false;  // magnetic disturbance detected during this step
  // Seed Figure 4: the two sensors side by side, in the walking direction's frame. The compass
  // azimuth of the step (NaN without a magnetometer), and the gyroscope's own, integrated from
  // the alignment it got when the heading filter started (NaN without a gyroscope): where the
  // two part, the compass is disturbed or the gyroscope drifts.
  double compass_azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  double gyro_azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  double e_m = 0, n_m = 0;  // local tangent plane at the traverse origin (east, north)
  double var_e = 0, var_n = 0, cov_en = 0;  // full 2x2 covariance of (e, n), m²
  // Seed §6: the altitude (relative to the start, absolute once a known point gives one), what
  // changed it, and the floor when the start floor is known. length_m is then the step's
  // horizontal length (the cosine of the slope applied).
  MotionType motion = MotionType::forward;  // seed §2: how the walker moved (Figure 2)
  double altitude_m = 0;
  AltitudeDatum altitude_datum = AltitudeDatum::start;  // what altitude_m is counted from
  VerticalMode vertical_mode = VerticalMode::level;
  std::optional<int> floor;
};

}  // namespace traverse::engine
