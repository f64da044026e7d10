#include "engine/angle.hpp"

#include <cmath>

namespace traverse::engine {

double wrap_pi(double a) {
  a = std::fmod(a + std::numbers::pi, 2 * std::numbers::pi);
  if (a <= 0) a += 2 * std::numbers::pi;
  return a - std::numbers::pi;
}

double wrap_2pi(double a) {
  a = std::fmod(a, 2 * std::numbers::pi);
  if (a < 0) a += 2 * std::numbers::pi;
  return a >= 2 * std::numbers::pi ? 0.0 : a;  // −1e−17 + 2π rounds to 2π
}

}  // namespace traverse::engine
