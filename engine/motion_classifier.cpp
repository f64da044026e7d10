#include "engine/motion_classifier.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/angle.hpp"

namespace traverse::engine {

namespace {

constexpr double kMaxYawGapS = 0.1;  // a longer gyroscope gap is not integrated across

}  // namespace

std::optional<Vec3> walking_forward(Vec3 up, Vec3 axis, double cos_m, double sin_m) {
  const Vec3 level = axis - dot(axis, up) * up;
  const double n = norm(level);
  if (!(n > 0.2 * norm(axis))) return std::nullopt;
  const Vec3 forward = level / n;
  const Vec3 right = cross(forward, up);  // clockwise of forward seen from above
  return cos_m * forward + sin_m * right;
}

std::optional<Vec3> walking_forward(Vec3 up, Vec3 axis, double misalignment_rad) {
  return walking_forward(up, axis, std::cos(misalignment_rad), std::sin(misalignment_rad));
}

MotionClassifier::MotionClassifier(MotionClassifierSettings s) : settings_(s) {
  if (!(s.history_s > 0.5) || s.max_samples < 16 || s.max_lag < 0 ||
      s.max_lag >= static_cast<int>(kPatternPoints) / 2)
    throw std::invalid_argument(
        "MotionClassifierSettings: need history_s > 0.5, max_samples >= 16 and 0 <= max_lag < " +
        std::to_string(kPatternPoints / 2));
  for (const MotionTemplate& t : settings_.dictionary) {
    std::array<double, kPatternSize> d{};
    for (std::size_t i = 0; i < kPatternSize; ++i) d[i] = static_cast<double>(t.shape[i]);
    templates_.push_back(d);
  }
}

void MotionClassifier::trim(double now) {
  while (!samples_.empty() && (samples_.size() > settings_.max_samples ||
                               samples_.front().t < now - settings_.history_s))
    samples_.pop_front();
  while (!yaw_.empty() &&
         (yaw_.size() > settings_.max_samples || yaw_.front().t < now - settings_.history_s))
    yaw_.pop_front();
}

void MotionClassifier::add_sample(double t, Vec3 f, Vec3 up, Vec3 forward) {
  // Re-orthogonalise: up and forward come from different estimators.
  Vec3 left = cross(up, forward);
  const double n = norm(left);
  if (!(n > 1e-6) || !is_finite(f)) return;
  left = left / n;
  const Vec3 fwd = cross(left, up);
  samples_.push_back({t, dot(f, fwd), dot(f, left), dot(f, up)});
  trim(t);
}

void MotionClassifier::add_walking_frame(double t, double forward, double left, double up) {
  if (!std::isfinite(forward + left + up)) return;
  samples_.push_back({t, forward, left, up});
  if ((samples_.size() & 7) == 0) trim(t);  // the history may exceed its span by a few samples
}

void MotionClassifier::add_yaw(double t, double rate) {
  if (!std::isfinite(rate)) return;
  yaw_.push_back({t, rate});
  trim(t);
}

std::optional<StepPattern> MotionClassifier::pattern(double t_start, double t_end) const {
  // The samples of the window and one either side, oldest first. The window is near the newest
  // end of the history: found from there, not by walking the whole buffer.
  const std::size_t n = samples_.size();
  if (n == 0) return std::nullopt;
  std::size_t k = 0;  // from the back: the last sample before the window, or the oldest
  while (k + 1 < n && samples_.from_back(k).t >= t_start) ++k;
  window_.clear();  // kept between steps: no allocation per step
  for (std::size_t i = k + 1; i-- > 0;) {
    const WalkingFrameSample& smp = samples_.from_back(i);
    window_.push_back(smp);
    if (smp.t > t_end) break;
  }
  return step_pattern(window_, t_start, t_end);
}

double MotionClassifier::rotation_rad(double t_start, double t_end) const {
  // Each sample's rate holds over the interval since the previous sample (as integrated by
  // the gyroscope), clipped to the window; the walk back from the newest sample stops at the
  // last one before the window.
  const std::size_t n = yaw_.size();
  if (n == 0) return 0;
  std::size_t k = 0;
  while (k + 1 < n && yaw_.from_back(k).t >= t_start) ++k;
  double angle = 0, previous = -1e300;
  for (std::size_t i = k + 1; i-- > 0;) {
    const YawSample& y = yaw_.from_back(i);
    const double dt = std::min(y.t, t_end) - std::max(previous, t_start);
    if (dt > 0 && y.t - previous <= kMaxYawGapS) angle += y.rate * dt;
    if (y.t >= t_end) break;
    previous = y.t;
  }
  return angle;
}

MotionResult MotionClassifier::classify(double t_start, double t_end,
                                        std::optional<double> vertical_rate) const {
  return classify_turned(t_start, t_end, rotation_rad(t_start, t_end), vertical_rate);
}

MotionResult MotionClassifier::classify_turned(double t_start, double t_end, double rotation,
                                               std::optional<double> vertical_rate) const {
  MotionResult r;
  const std::optional<StepPattern> p = pattern(t_start, t_end);
  if (!p) return r;
  r.rms_mps2 = p->rms_mps2;
  if (p->rms_mps2 < settings_.standing_rms_mps2) {
    r.type = MotionType::standing;
    r.confidence = 1.0 - p->rms_mps2 / settings_.standing_rms_mps2;
    return r;
  }

  std::array<bool, kMotionTypes> possible{};
  possible.fill(true);
  possible[index_of(MotionType::standing)] = false;
  if (std::abs(rotation) < settings_.turning_min_deg * kDeg)
    possible[index_of(MotionType::turning)] = false;
  if (vertical_rate) {
    const double v = *vertical_rate;
    if (std::abs(v) <= settings_.level_rate_m_s) {
      possible[index_of(MotionType::stairs_up)] = possible[index_of(MotionType::stairs_down)] =
          false;
    } else if (std::abs(v) >= settings_.stairs_rate_m_s) {
      const MotionType stairs = v > 0 ? MotionType::stairs_up : MotionType::stairs_down;
      for (const MotionType m : kAllMotionTypes) possible[index_of(m)] = m == stairs;
    }
  }

  std::array<double, kMotionTypes> score{};
  score.fill(-2.0);
  const ShiftedShape shifted(p->shape);
  // Every template at lag 0 first; the time shifts are searched only for the templates that can
  // still win or be the runner-up (a shift of ±2 of 32 points moves a correlation by well under
  // 0.1 on these smooth patterns).
  constexpr double kShiftGain = 0.1;
  const auto dictionary = settings_.dictionary;
  std::array<double, 64> at0{};
  const std::size_t count = std::min({dictionary.size(), templates_.size(), at0.size()});
  double best0 = -2;
  for (std::size_t i = 0; i < count; ++i) {
    at0[i] = possible[index_of(dictionary[i].type)]
                 ? shape_correlation_at(templates_[i], shifted, 0)
                 : -2.0;
    best0 = std::max(best0, at0[i]);
  }
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t k = index_of(dictionary[i].type);
    if (!possible[k]) continue;
    double c = at0[i];
    if (c >= best0 - kShiftGain)
      for (int lag = -settings_.max_lag; lag <= settings_.max_lag; ++lag)
        if (lag != 0) c = std::max(c, shape_correlation_at(templates_[i], shifted, lag));
    score[k] = std::max(score[k], c);
  }
  std::size_t best = 0;
  double s1 = -2, s2 = -2;  // the best and the runner-up motion's scores
  for (std::size_t k = 0; k < kMotionTypes; ++k) {
    if (score[k] > s1) {
      s2 = s1;
      s1 = score[k];
      best = k;
    } else if (score[k] > s2) {
      s2 = score[k];
    }
  }
  if (s1 <= -2) return r;  // no template for any possible motion
  r.type = kAllMotionTypes[best];
  r.azimuth_offset_rad = azimuth_offset_rad(r.type);
  r.confidence = s2 <= -2 ? std::clamp(s1, 0.0, 1.0) : std::clamp(s1 - s2, 0.0, 1.0);
  return r;
}

}  // namespace traverse::engine
