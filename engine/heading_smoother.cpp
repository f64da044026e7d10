#include "engine/heading_smoother.hpp"

#include <cmath>
#include <numbers>

#include "engine/heading_filter.hpp"
#include "engine/traverse.hpp"

namespace traverse {

void smooth_headings(std::vector<Step>& steps, const std::vector<HeadingRecord>& r) {
  const std::size_t n = std::min(steps.size(), r.size());
  if (n == 0) return;
  constexpr double kDeg = std::numbers::pi / 180.0;
  // Backward pass: x_s(k) = x(k) + C (x_s(k+1) − x_pred(k+1)), C = P(k) Fᵀ P_pred(k+1)⁻¹,
  // with F = [[1, −dt], [0, 1]] the filter's transition between the two steps.
  std::vector<double> o_s(n), b_s(n), p_s(n);
  double so = r[n - 1].o, sb = r[n - 1].b;
  double s_oo = r[n - 1].p[0], s_ob = r[n - 1].p[1], s_bb = r[n - 1].p[2];
  o_s[n - 1] = so;
  b_s[n - 1] = sb;
  p_s[n - 1] = s_oo;
  for (std::size_t k = n - 1; k-- > 0;) {
    const HeadingRecord& a = r[k];
    const HeadingRecord& nx = r[k + 1];
    // Where the chain is broken (no filter, or a singular prediction) the smoothed state starts
    // again from the filtered one.
    auto restart = [&] {
      so = a.o;
      sb = a.b;
      s_oo = a.p[0];
      s_ob = a.p[1];
      s_bb = a.p[2];
    };
    if (!a.valid || !nx.valid) {
      restart();
    } else {
      const double dt = nx.dt;
      // P Fᵀ
      const double pf00 = a.p[0] - dt * a.p[1], pf01 = a.p[1];
      const double pf10 = a.p[1] - dt * a.p[2], pf11 = a.p[2];
      // P_pred⁻¹
      const double q00 = nx.p_pred[0], q01 = nx.p_pred[1], q11 = nx.p_pred[2];
      const double det = q00 * q11 - q01 * q01;
      if (!(det > 0)) {
        restart();
      } else {
        const double i00 = q11 / det, i01 = -q01 / det, i11 = q00 / det;
        const double c00 = pf00 * i00 + pf01 * i01, c01 = pf00 * i01 + pf01 * i11;
        const double c10 = pf10 * i00 + pf11 * i01, c11 = pf10 * i01 + pf11 * i11;
        const double dox = wrap_pi(so - nx.o_pred), dbx = sb - nx.b_pred;
        const double no = wrap_pi(a.o + c00 * dox + c01 * dbx);
        const double nb = a.b + c10 * dox + c11 * dbx;
        // P_s = P + C (P_s(k+1) − P_pred(k+1)) Cᵀ
        const double d00 = s_oo - q00, d01 = s_ob - q01, d11 = s_bb - q11;
        const double e00 = c00 * d00 + c01 * d01, e01 = c00 * d01 + c01 * d11;
        const double e10 = c10 * d00 + c11 * d01, e11 = c10 * d01 + c11 * d11;
        s_oo = a.p[0] + e00 * c00 + e01 * c01;
        s_ob = a.p[1] + e00 * c10 + e01 * c11;
        s_bb = a.p[2] + e10 * c10 + e11 * c11;
        so = no;
        sb = nb;
      }
    }
    o_s[k] = so;
    b_s[k] = sb;
    p_s[k] = s_oo;
  }
  Traverse tr;
  for (std::size_t k = 0; k < n; ++k) {
    Step& s = steps[k];
    if (r[k].valid) {
      s.azimuth_deg = wrap_2pi(r[k].psi_g + o_s[k] + r[k].offset) / kDeg;
      s.sigma_azimuth_deg = std::sqrt(std::max(p_s[k], 0.0)) / kDeg;
    }
    tr.add({s.length_m, s.sigma_length_m, s.azimuth_deg * kDeg, s.sigma_azimuth_deg * kDeg});
    tr.store(s);
  }
}

}  // namespace traverse
