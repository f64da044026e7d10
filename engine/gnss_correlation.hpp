#pragma once
// How long a receiver's error lasts, from its fixes alone. Over Δt a first-order Gauss–Markov
// error of σ per axis changes by E|Δb|² = 2 σ² (1 − e^(−Δt/τ)) ≈ 2 σ² Δt / τ per axis, and over a
// second dead reckoning's own error changes by centimetres, so the scatter of consecutive
// residuals (fix − DR) measures 1/τ. The median of the pairs' rates (robust to a multipath jump)
// is ln 2 times their mean (a χ²(2)/2 variable). Outdoors a phone's τ is tens of seconds;
// indoors, where it repeats and extrapolates, minutes to hours.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

namespace traverse::engine {

struct FixCorrelation {
  // Pairs of fixes further apart than this are not consecutive epochs of a 1 Hz receiver.
  static constexpr double kMaxPairGapS = 2.0;
  std::size_t window = 0;  // the latest pairs kept; 0: all
  std::vector<double> rates;

  // Two consecutive fixes' residuals (fix − DR), Δt apart, σ per axis each.
  void add(double dt_s, double d_residual_e_m, double d_residual_n_m, double sigma1_m,
           double sigma2_m) {
    if (!(dt_s > 0) || dt_s > kMaxPairGapS) return;
    const double var = 0.5 * (sigma1_m * sigma1_m + sigma2_m * sigma2_m);
    if (!(var > 0)) return;
    const double d2 = d_residual_e_m * d_residual_e_m + d_residual_n_m * d_residual_n_m;
    rates.push_back(0.5 * d2 / (2 * var * dt_s));
    if (window > 0 && rates.size() > window) rates.erase(rates.begin());
  }

  std::size_t pairs() const { return rates.size(); }

  // τ in seconds (∞ for fixes that never change).
  double tau_s() const {
    if (rates.empty()) return NAN;
    std::vector<double> r = rates;
    std::nth_element(r.begin(), r.begin() + static_cast<long>(r.size() / 2), r.end());
    const double rate = r[r.size() / 2] / std::numbers::ln2;
    return rate > 0 ? 1.0 / rate : INFINITY;
  }
};

}  // namespace traverse::engine
