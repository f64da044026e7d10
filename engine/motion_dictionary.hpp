#pragma once
// The dictionary of step patterns (seed §2: "several movements of interest were discretized in
// order to get a dictionary of patterns to match"). A step's pattern is its specific force in
// the walking frame (forward, left, up) from one foot strike to the next, resampled to a fixed
// number of points per axis, each axis's mean removed (gravity, and any tilt of the up
// estimate), scaled to unit norm: the shape of the step, whatever its duration and intensity.
// The phase between the surge and the vertical impact tells forwards from backwards, the axis
// of the surge tells sideways, the vertical harmonics tell stairs. A template is the mean shape
// of many labelled steps of one motion; the learner builds them from labelled walks (the
// simulator's `motion-patterns`, see tools/learn_motion_dictionary.cpp).
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "engine/motion_type.hpp"

namespace traverse::engine {

// Per axis: a step of 0.5–0.7 s sampled at 100 Hz has 50–70 samples, so 32 points keep the
// first few harmonics of the step frequency.
inline constexpr std::size_t kPatternPoints = 32;
inline constexpr std::size_t kPatternSize = 3 * kPatternPoints;  // forward, left, up

using PatternShape = std::array<double, kPatternSize>;

struct WalkingFrameSample {  // specific force along the walking axes, m/s²
  double t = 0, forward = 0, left = 0, up = 0;
};

struct StepPattern {
  PatternShape shape{};  // unit norm (all zero if the step had no acceleration at all)
  double rms_mps2 = 0;   // RMS of the acceleration about its means: the step's intensity
};

// The pattern of the step [t_start, t_end] from samples in time order that cover it (they may
// reach beyond it). Nothing when they do not cover it, leave a gap of more than a quarter of
// the step, or the step is shorter than 0.15 s or longer than 3 s.
std::optional<StepPattern> step_pattern(std::span<const WalkingFrameSample> samples, double t_start,
                                        double t_end);

// Correlation of a unit-norm template with a unit-norm shape, the best over circular time
// shifts of up to max_lag points (the same shift on every axis): the step detector's timing of
// the foot strike wanders by a few hundredths of a second.
// A shape laid out for correlation at every lag: each axis twice in a row, so that every
// circular shift is a contiguous run. Built once per step, matched against every template.
struct ShiftedShape {
  std::array<double, 2 * kPatternSize> twice{};
  explicit ShiftedShape(const PatternShape& shape);
};
double shape_correlation(std::span<const float, kPatternSize> templ, const ShiftedShape& shape,
                         int max_lag);
// At one lag only; templates as doubles too (a classifier converts its dictionary once).
double shape_correlation_at(std::span<const float, kPatternSize> templ, const ShiftedShape& shape,
                            int lag);
double shape_correlation_at(std::span<const double, kPatternSize> templ, const ShiftedShape& shape,
                            int lag);
double shape_correlation(std::span<const float, kPatternSize> templ, const PatternShape& shape,
                         int max_lag);

struct MotionTemplate {
  MotionType type = MotionType::forward;
  std::array<float, kPatternSize> shape{};  // unit norm
};

// The dictionary the engine ships with, learnt from the simulator
// (data/motion_dictionary_data.cpp).
std::span<const MotionTemplate> default_motion_dictionary();

// Accumulates labelled step patterns and makes one template per motion and variant (e.g. the
// device placement: a belt unit and a hand-held phone see the same motion with different axis
// gains).
class MotionDictionaryLearner {
 public:
  explicit MotionDictionaryLearner(int max_lag = 2, std::size_t min_steps = 5)
      : max_lag_(max_lag), min_steps_(min_steps) {}

  void add(MotionType type, const StepPattern& pattern, int variant = 0);
  std::size_t count(MotionType type, int variant = 0) const;

  // The mean shape of each group with at least min_steps patterns, in the order of the motion
  // types then the variants. Each pattern is aligned (circular shift within ±max_lag) on the
  // group's first mean before the final mean, so the timing jitter does not blur the template.
  std::vector<MotionTemplate> templates() const;

 private:
  struct Group {
    MotionType type;
    int variant;
    std::vector<PatternShape> shapes;
  };
  int max_lag_;
  std::size_t min_steps_;
  std::vector<Group> groups_;
};

}  // namespace traverse::engine
