#include <algorithm>
#include <cmath>

#include "tests/bench/accuracy.hpp"

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double k = p / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(k));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (k - static_cast<double>(lo)) * (v[hi] - v[lo]);
}
