#include "engine/heading_smoother.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/angle.hpp"
#include "engine/heading_filter.hpp"
#include "engine/traverse.hpp"

namespace traverse::engine {

namespace {
using Mat3 = Eigen::Matrix3d;
using Vec3d = Eigen::Vector3d;

Mat3 unpack(const double (&p)[6]) {
  Mat3 m;
  m << p[0], p[1], p[3], p[1], p[2], p[4], p[3], p[4], p[5];
  return m;
}
}  // namespace

void smooth_headings(std::vector<Step>& steps, const std::vector<HeadingRecord>& r) {
  const std::size_t n = std::min(steps.size(), r.size());
  if (n == 0) return;
  // Backward pass: x_s(k) = x(k) + C (x_s(k+1) − x_pred(k+1)), C = P(k) Fᵀ P_pred(k+1)⁻¹,
  // with F = [[1, −dt, 0], [0, 1, 0], [0, 0, φ]] the filter's transition between the two steps.
  std::vector<double> o_s(n), p_s(n);
  Vec3d xs(r[n - 1].o, r[n - 1].b, r[n - 1].c);
  Mat3 ps = unpack(r[n - 1].p);
  o_s[n - 1] = xs(0);
  p_s[n - 1] = ps(0, 0);
  for (std::size_t k = n - 1; k-- > 0;) {
    const HeadingRecord& a = r[k];
    const HeadingRecord& nx = r[k + 1];
    const Vec3d x(a.o, a.b, a.c);
    const Mat3 p = unpack(a.p);
    // Where the chain is broken (no filter, a filter started again, or a singular prediction)
    // the smoothed state starts again from the filtered one.
    bool restart = !a.valid || !nx.valid || nx.starts;
    if (!restart) {
      Mat3 f = Mat3::Identity();
      f(0, 1) = -nx.dt;
      f(2, 2) = nx.phi;
      const Mat3 q = unpack(nx.p_pred);
      // Without a compass error state (σ_c = 0) its row and column are zero: invert the rest.
      const int m = q(2, 2) > 0 ? 3 : 2;
      const Eigen::MatrixXd qm = q.topLeftCorner(m, m);
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(qm);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(qm.determinant() > 0)) {
        restart = true;
      } else {
        const Eigen::MatrixXd pf = (p * f.transpose()).leftCols(m);
        const Eigen::MatrixXd gain = ldlt.solve(pf.transpose()).transpose();  // 3 × m
        Vec3d d(wrap_pi(xs(0) - nx.o_pred), xs(1) - nx.b_pred, xs(2) - nx.c_pred);
        Vec3d nxs = x + gain * d.head(m);
        nxs(0) = wrap_pi(nxs(0));
        const Eigen::MatrixXd dp = (ps - q).topLeftCorner(m, m);
        ps = p + gain * dp * gain.transpose();
        xs = nxs;
      }
    }
    if (restart) {
      xs = x;
      ps = p;
    }
    o_s[k] = xs(0);
    p_s[k] = ps(0, 0);
  }
  Traverse tr;
  for (std::size_t k = 0; k < n; ++k) {
    Step& s = steps[k];
    if (r[k].valid) {
      s.azimuth_deg = wrap_2pi(r[k].psi_g + o_s[k] + r[k].offset) / kDeg;
      // As in real time, an offset nothing observed (no compass, no GNSS heading) is "unknown"
      // at π: the smoother's σ of it grows past any angle's meaning.
      s.sigma_azimuth_deg = std::min(std::sqrt(std::max(p_s[k], 0.0)), std::numbers::pi) / kDeg;
    }
    tr.add({s.length_m, s.sigma_length_m, s.azimuth_deg * kDeg, s.sigma_azimuth_deg * kDeg});
    tr.store(s);
  }
}

}  // namespace traverse::engine
