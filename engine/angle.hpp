#pragma once
// Angles: the engine works in radians; degrees are for people (inputs, outputs, settings).
#include <numbers>

namespace traverse::engine {

inline constexpr double kDeg = std::numbers::pi / 180.0;  // one degree in radians

double wrap_pi(double a);   // (−π, π]
double wrap_2pi(double a);  // [0, 2π)

}  // namespace traverse::engine
