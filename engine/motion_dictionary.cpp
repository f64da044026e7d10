#include "engine/motion_dictionary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

namespace traverse::engine {

namespace {

constexpr double kMinStepS = 0.15, kMaxStepS = 3.0;

// Index of point i shifted by lag within its axis (circular: a step pattern repeats).
std::size_t shifted(std::size_t i, int lag) {
  const std::size_t axis = i / kPatternPoints, k = i % kPatternPoints;
  const auto n = static_cast<int>(kPatternPoints);
  const auto j = static_cast<std::size_t>(((static_cast<int>(k) + lag) % n + n) % n);
  return axis * kPatternPoints + j;
}

template <class A, class B>
double correlation_at(const A& a, const B& b, int lag) {
  double s = 0;
  for (std::size_t i = 0; i < kPatternSize; ++i)
    s += static_cast<double>(a[i]) * static_cast<double>(b[shifted(i, lag)]);
  return s;
}

void normalise(PatternShape& v) {
  double e = 0;
  for (const double x : v) e += x * x;
  if (!(e > 0)) return;
  const double k = 1.0 / std::sqrt(e);
  for (double& x : v) x *= k;
}

}  // namespace

std::optional<StepPattern> step_pattern(std::span<const WalkingFrameSample> s, double t_start,
                                        double t_end) {
  const double duration = t_end - t_start;
  if (!(duration >= kMinStepS && duration <= kMaxStepS) || s.size() < 2) return std::nullopt;
  const double max_gap = duration / 4;
  if (s.front().t > t_start + max_gap || s.back().t < t_end - max_gap) return std::nullopt;

  StepPattern p;
  std::array<double, 3> mean{};
  std::size_t j = 0;  // s[j].t <= tau < s[j + 1].t, walking forwards
  for (std::size_t i = 0; i < kPatternPoints; ++i) {
    const double tau =
        t_start + (static_cast<double>(i) + 0.5) * duration / static_cast<double>(kPatternPoints);
    while (j + 2 < s.size() && s[j + 1].t <= tau) ++j;
    const WalkingFrameSample& a = s[j];
    const WalkingFrameSample& b = s[j + 1];
    if (b.t - a.t > max_gap) return std::nullopt;
    const double w = b.t > a.t ? std::clamp((tau - a.t) / (b.t - a.t), 0.0, 1.0) : 0.0;
    const double v[3] = {a.forward + w * (b.forward - a.forward), a.left + w * (b.left - a.left),
                         a.up + w * (b.up - a.up)};
    for (std::size_t axis = 0; axis < 3; ++axis) {
      p.shape[axis * kPatternPoints + i] = v[axis];
      mean[axis] += v[axis] / static_cast<double>(kPatternPoints);
    }
  }
  double energy = 0;
  for (std::size_t i = 0; i < kPatternSize; ++i) {
    p.shape[i] -= mean[i / kPatternPoints];
    energy += p.shape[i] * p.shape[i];
  }
  p.rms_mps2 = std::sqrt(energy / static_cast<double>(kPatternPoints));
  if (energy > 1e-12)
    normalise(p.shape);
  else
    p.shape.fill(0.0);
  return p;
}

ShiftedShape::ShiftedShape(const PatternShape& shape) {
  constexpr std::size_t n = kPatternPoints;
  for (std::size_t axis = 0; axis < 3; ++axis)
    for (std::size_t k = 0; k < n; ++k)
      twice[axis * 2 * n + k] = twice[axis * 2 * n + n + k] = shape[axis * n + k];
}

namespace {

// The same sum as correlation_at, without a modulo in the inner loop.
template <class T>
double correlation_shifted(const T* templ, const ShiftedShape& shape, int lag) {
  constexpr std::size_t n = kPatternPoints;
  static_assert(n % 4 == 0);
  const auto offset = static_cast<std::size_t>(((lag % static_cast<int>(n)) + static_cast<int>(n)) %
                                               static_cast<int>(n));
  // Four running sums: independent chains the processor overlaps.
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const T* a = templ + axis * n;
    const double* b = shape.twice.data() + axis * 2 * n + offset;
    for (std::size_t i = 0; i < n; i += 4) {
      s0 += static_cast<double>(a[i]) * b[i];
      s1 += static_cast<double>(a[i + 1]) * b[i + 1];
      s2 += static_cast<double>(a[i + 2]) * b[i + 2];
      s3 += static_cast<double>(a[i + 3]) * b[i + 3];
    }
  }
  return (s0 + s1) + (s2 + s3);
}

}  // namespace

double shape_correlation_at(std::span<const float, kPatternSize> templ, const ShiftedShape& shape,
                            int lag) {
  return correlation_shifted(templ.data(), shape, lag);
}

double shape_correlation_at(std::span<const double, kPatternSize> templ, const ShiftedShape& shape,
                            int lag) {
  return correlation_shifted(templ.data(), shape, lag);
}

double shape_correlation(std::span<const float, kPatternSize> templ, const ShiftedShape& shape,
                         int max_lag) {
  const int lag_max = std::clamp(max_lag, 0, static_cast<int>(kPatternPoints) - 1);
  double best = -2;
  for (int lag = -lag_max; lag <= lag_max; ++lag)
    best = std::max(best, shape_correlation_at(templ, shape, lag));
  return best;
}

double shape_correlation(std::span<const float, kPatternSize> templ, const PatternShape& shape,
                         int max_lag) {
  return shape_correlation(templ, ShiftedShape(shape), max_lag);
}

void MotionDictionaryLearner::add(MotionType type, const StepPattern& pattern, int variant) {
  if (!(pattern.rms_mps2 > 0)) return;  // no shape to learn
  auto it = std::find_if(groups_.begin(), groups_.end(),
                         [&](const Group& g) { return g.type == type && g.variant == variant; });
  if (it == groups_.end()) it = groups_.insert(groups_.end(), Group{type, variant, {}});
  it->shapes.push_back(pattern.shape);
}

std::size_t MotionDictionaryLearner::count(MotionType type, int variant) const {
  for (const Group& g : groups_)
    if (g.type == type && g.variant == variant) return g.shapes.size();
  return 0;
}

std::vector<MotionTemplate> MotionDictionaryLearner::templates() const {
  std::vector<const Group*> order;
  for (const Group& g : groups_)
    if (g.shapes.size() >= min_steps_) order.push_back(&g);
  std::sort(order.begin(), order.end(), [](const Group* a, const Group* b) {
    return std::tuple(index_of(a->type), a->variant) < std::tuple(index_of(b->type), b->variant);
  });
  std::vector<MotionTemplate> out;
  for (const Group* g : order) {
    PatternShape first{};
    for (const PatternShape& s : g->shapes)
      for (std::size_t i = 0; i < kPatternSize; ++i) first[i] += s[i];
    normalise(first);
    PatternShape aligned{};
    for (const PatternShape& s : g->shapes) {
      int best_lag = 0;
      double best = -2;
      for (int lag = -max_lag_; lag <= max_lag_; ++lag) {
        const double c = correlation_at(first, s, lag);
        if (c > best) {
          best = c;
          best_lag = lag;
        }
      }
      for (std::size_t i = 0; i < kPatternSize; ++i) aligned[i] += s[shifted(i, best_lag)];
    }
    normalise(aligned);
    MotionTemplate t;
    t.type = g->type;
    for (std::size_t i = 0; i < kPatternSize; ++i) t.shape[i] = static_cast<float>(aligned[i]);
    out.push_back(t);
  }
  return out;
}

}  // namespace traverse::engine
