#pragma once
// Which way each step moved the walker (seed §2, Figure 2: "pattern recognition on the 3D
// acceleration ... forwards-backwards movements as well as side-stepping"), so that the
// measured azimuth of walk is corrected by the displacement (0, 180°, ±90°) and turning on the
// spot or standing moves nobody.
//
// The caller feeds every accelerometer sample with the up direction and the walking frame's
// forward direction, and every gyroscope sample's rate about the vertical; at each step the
// step detector reports, it asks classify(t_start, t). The classifier keeps the last few
// seconds of the acceleration in the (forward, left, up) frame in a bounded ring.
//
// A step is decided in this order:
//   1. standing: the step's acceleration about its means is below standing_rms_mps2;
//   2. the nearest template of the dictionary by correlation of the step's pattern
//      (motion_dictionary.hpp), among the motions still possible:
//      - turning on the spot only if the step turned the walker by turning_min_deg or more
//        (forward steps round a corner turn as much, but surge: the template tells them apart),
//      - with a vertical rate (e.g. from the barometer): stairs only when climbing or descending
//        at stairs_rate_m_s or faster, and then only stairs that way; none when level.
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "engine/fifo.hpp"
#include "engine/motion_dictionary.hpp"
#include "engine/motion_type.hpp"
#include "engine/vec3.hpp"

namespace traverse::engine {

struct MotionClassifierSettings {
  // The step detector confirms a walk after three steps and holds each ≈ 0.3–0.45 s, so a walk's
  // first step is decided up to ≈ 3 s after it began.
  double history_s = 4.0;
  std::size_t max_samples = 1024;   // bound on the ring whatever the sample rate
  int max_lag = 2;                  // ±2 of 32 points: ±35 ms of foot-strike timing at 1.8 Hz
  double standing_rms_mps2 = 0.25;  // below walking's ≈ 1.5–3 m/s², above sway and sensor noise
  double turning_min_deg = 15;    // on-the-spot steps turn 30–45°, straight steps ±5° (pelvis)
  double stairs_rate_m_s = 0.15;  // stairs: ≈ 0.17 m × 1.5–1.8 Hz ≈ 0.3 m/s; ramps stay below
  double level_rate_m_s = 0.07;
  std::span<const MotionTemplate> dictionary = default_motion_dictionary();
};

struct MotionResult {
  MotionType type = MotionType::forward;
  double azimuth_offset_rad = 0;  // displacement azimuth − facing azimuth, clockwise
  // 0..1. Templates: the correlation margin of the chosen motion over the runner-up. Standing:
  // how far below the threshold. 0 when the step could not be assessed (samples missing): the
  // type is then forward, the safe default of PDR.
  double confidence = 0;
  double rms_mps2 =
      std::numeric_limits<double>::quiet_NaN();  // of the step's acceleration, gravity removed
                                                 // (NaN: not assessed)
};

// The walking frame's forward direction in device coordinates: the device's forward axis
// levelled (its component orthogonal to up), turned clockwise about up by the misalignment (the
// clockwise angle from the levelled forward axis to the facing direction, as
// MisalignmentEstimator gives it). Nothing when the forward axis is within ≈ 12° of vertical.
std::optional<Vec3> walking_forward(Vec3 up_device, Vec3 forward_axis_device,
                                    double misalignment_rad);
// The same with the misalignment's cosine and sine given (per sample, no trigonometry).
std::optional<Vec3> walking_forward(Vec3 up_device, Vec3 forward_axis_device, double cos_m,
                                    double sin_m);

class MotionClassifier {
 public:
  explicit MotionClassifier(MotionClassifierSettings s = {});

  // One accelerometer sample, t strictly increasing: the specific force (m/s², gravity
  // included), the up direction (unit) and the walking forward direction (unit, horizontal:
  // walking_forward), all in device coordinates.
  void add_sample(double t, Vec3 f_device, Vec3 up_device, Vec3 forward_device);
  // The same sample already in the walking frame (a caller that keeps the frame between
  // samples: it turns slowly against the accelerometer rate).
  void add_walking_frame(double t, double forward, double left, double up);
  // One gyroscope sample, t strictly increasing: the rate about the vertical, rad/s, positive
  // counter-clockwise seen from above (dot(ω, up) in device coordinates).
  void add_yaw(double t, double yaw_rate_rad_s);

  // The motion of the step [t_start, t_end] (StepEvent::t_start, StepEvent::t); optionally the
  // vertical rate of the walker over it, m/s, positive up.
  MotionResult classify(double t_start, double t_end,
                        std::optional<double> vertical_rate_m_s = std::nullopt) const;
  // The same with the step's rotation about the vertical given by a caller that integrates the
  // gyroscope itself (then add_yaw is not needed).
  MotionResult classify_turned(double t_start, double t_end, double rotation_rad,
                               std::optional<double> vertical_rate_m_s = std::nullopt) const;

  // The pieces, for learning and for diagnostics.
  std::optional<StepPattern> pattern(double t_start, double t_end) const;
  double rotation_rad(double t_start, double t_end) const;  // about the vertical, ccw positive
  std::size_t buffered() const { return samples_.size(); }

  const MotionClassifierSettings& settings() const { return settings_; }

 private:
  struct YawSample {
    double t = 0, rate = 0;
  };
  void trim(double now);

  MotionClassifierSettings settings_;
  std::vector<std::array<double, kPatternSize>> templates_;  // the dictionary's, as doubles
  Fifo<WalkingFrameSample> samples_;
  mutable std::vector<WalkingFrameSample> window_;  // scratch of pattern()
  Fifo<YawSample> yaw_;
};

}  // namespace traverse::engine
