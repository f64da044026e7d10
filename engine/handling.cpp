#include "engine/handling.hpp"

#include <cmath>

namespace traverse::engine {

namespace {
// The device held in front turns 0.14 rad in a median step (IPIN 2023: 99th percentile
// 0.34–0.39); a limb's swing turns it about once its range of motion a step: 40–45° for a thigh
// (Perry & Burnfield, Gait Analysis, 2nd ed., 2010: hip flexion–extension in gait), ≈ 60° for a
// hand swinging at the side (ibid. ch. 8: 30–45° at the shoulder, the elbow's swing besides).
// A step turned more than 1.2 rad (≈ 70°, beyond those swings, though a pocket's phone jolted
// about its other axes comes near it: hence the rhythm's test too) may be handling; a spell of
// it goes on while each step turns the device more than half that.
constexpr double kTurnedRad = 1.2;
constexpr double kStillTurnedRad = 0.6;
// A walk's first step has no stride before it: leaving standing swings a pocket's phone
// through a whole swing at once (the Sensor Logger pocket walk: 1.5 rad), so only a turn of
// twice the widest swing a limb gives a carried device in a step (a swinging hand's ≈ 60°)
// starts a spell there.
constexpr double kTurnedOverRad = 2.1;
// A limb's swing comes back each stride to within its stride-to-stride variability, a few
// degrees (joint angles in gait repeat from one cycle to the next within a few degrees:
// Winter 1984, Hum. Mov. Sci. 3:51); 0.2 rad (≈ 11°, a quarter of a thigh's range) left over
// a stride is not a swing. One stride that happens to come back proves little amid a gesture;
// two in a row are a rhythm, and end a spell.
constexpr double kSwingWindingRad = 0.2;
constexpr int kSwingStridesToEnd = 2;
// A walk's first steps are decided together once it is confirmed (StepDetectorSettings: three
// in rhythm, up to 1.6 s apart, held 0.3–0.45 s): the oldest stride judged then began ≈ 6 s ago.
constexpr double kHistoryS = 8.0;
constexpr std::size_t kMaxMarks = 4096;  // 8 s at 500 Hz
constexpr double kMaxGapS = 0.5;         // a longer gap in the gyroscope integrates nothing
}  // namespace

void HandlingDetector::on_gyro(double t, const Vec3& omega, const Vec3& up) {
  const double dt = t - t_gyro_;
  t_gyro_ = t;
  if (dt > 0 && dt < kMaxGapS) {
    const Vec3 horizontal = omega - dot(omega, up) * up;
    path_rad_ += norm(horizontal) * dt;
    winding_ = winding_ + dt * horizontal;
  }
  marks_.push_back({t, path_rad_, winding_});
  while (marks_.size() > kMaxMarks || marks_.front().t < t - kHistoryS) marks_.pop_front();
}

const HandlingDetector::Mark& HandlingDetector::mark_at(double t) const {
  for (std::size_t i = 0; i < marks_.size(); ++i)
    if (marks_.from_back(i).t <= t) return marks_.from_back(i);
  return marks_.front();
}

StepRotation HandlingDetector::measure(double t_start, double t) const {
  StepRotation r;
  if (marks_.empty()) return r;
  r.stride = t_start == previous_end_;
  const Mark& begin = mark_at(r.stride ? previous_start_ : t_start);
  const Mark& end = mark_at(t);
  r.path_rad = end.path_rad - mark_at(t_start).path_rad;
  r.winding_rad = norm(end.winding - begin.winding);
  return r;
}

bool HandlingDetector::handled(double t_start, double t) {
  const StepRotation r = measure(t_start, t);
  previous_start_ = t_start;
  previous_end_ = t;
  const bool wound = r.winding_rad > kSwingWindingRad;
  if (handled_) {
    swing_strides_ = wound ? 0 : swing_strides_ + 1;
    handled_ = r.path_rad > kStillTurnedRad && swing_strides_ < kSwingStridesToEnd;
  } else {
    swing_strides_ = 0;
    handled_ = wound && r.path_rad > (r.stride ? kTurnedRad : kTurnedOverRad);
  }
  return handled_;
}

}  // namespace traverse::engine
