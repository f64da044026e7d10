#include "engine/adjustment.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <string>

#include "engine/angle.hpp"

namespace traverse::engine {
namespace {

using Mat2 = Eigen::Matrix2d;
using Vec2 = Eigen::Vector2d;  // (east, north)

// Normal equations of a chain of summits: observations of single summits (known points) and of
// differences of neighbours (steps). The matrix is block tridiagonal: D_j on the diagonal and
// −P_j between summits j and j + 1, P_j the weight of step j.
struct ChainNormals {
  std::vector<Mat2> diag, link, schur_inv;
  std::vector<Vec2> rhs;

  explicit ChainNormals(std::size_t summits)
      : diag(summits, Mat2::Zero()),
        link(summits > 0 ? summits - 1 : 0, Mat2::Zero()),
        schur_inv(summits, Mat2::Zero()),
        rhs(summits, Vec2::Zero()) {}

  // x_{i+1} − x_i ≈ misfit with weight P.
  void add_step(std::size_t i, const Mat2& weight, const Vec2& misfit) {
    const Vec2 pm = weight * misfit;
    diag[i] += weight;
    diag[i + 1] += weight;
    link[i] += weight;
    rhs[i] -= pm;
    rhs[i + 1] += pm;
  }

  // x_j ≈ misfit with weight w·I.
  void add_point(std::size_t j, double weight, const Vec2& misfit) {
    diag[j] += weight * Mat2::Identity();
    rhs[j] += weight * misfit;
  }

  // Block elimination forwards: S_0 = D_0, S_j = D_j − P_{j−1} S_{j−1}⁻¹ P_{j−1}. Every S_j is a
  // Schur complement of a leading block of a positive definite matrix, hence invertible.
  void factor() {
    for (std::size_t j = 0; j < diag.size(); ++j) {
      Mat2 s = diag[j];
      if (j > 0) s -= link[j - 1] * schur_inv[j - 1] * link[j - 1];
      const Mat2 inv = s.inverse();
      schur_inv[j] = 0.5 * (inv + inv.transpose());
    }
  }

  std::vector<Vec2> solve() const {
    const std::size_t m = diag.size();
    std::vector<Vec2> y(rhs);
    for (std::size_t j = 1; j < m; ++j) y[j] += link[j - 1] * (schur_inv[j - 1] * y[j - 1]);
    std::vector<Vec2> x(m);
    x[m - 1] = schur_inv[m - 1] * y[m - 1];
    for (std::size_t j = m - 1; j-- > 0;) x[j] = schur_inv[j] * (y[j] + link[j] * x[j + 1]);
    return x;
  }

  // Diagonal blocks of the inverse, backwards: Z_n = S_n⁻¹, Z_j = S_j⁻¹ + G Z_{j+1} Gᵀ with
  // G = S_j⁻¹ P_j (the smoother's recursion; both terms are positive, so no cancellation).
  std::vector<Mat2> inverse_diagonal() const {
    const std::size_t m = diag.size();
    std::vector<Mat2> z(m);
    z[m - 1] = schur_inv[m - 1];
    for (std::size_t j = m - 1; j-- > 0;) {
      const Mat2 g = schur_inv[j] * link[j];
      z[j] = schur_inv[j] + g * z[j + 1] * g.transpose();
    }
    return z;
  }
};

// One step linearised at the current summits (Gauss–Newton on d, α).
struct StepObservation {
  double length_m, azimuth_rad, var_length, var_azimuth;

  // Weight and misfit of the displacement x_{i+1} − x_i, and the current length and azimuth.
  struct Linear {
    Mat2 weight;
    Vec2 misfit;
    double length, azimuth;
  };

  Linear linearise(const Vec2& delta, double floor_var) const {
    const double rho = delta.norm();
    const double a = std::atan2(delta.x(), delta.y());
    const double s = std::sin(a), c = std::cos(a);
    Mat2 j;
    j << s, rho * c, c, -rho * s;
    const Vec2 r(length_m - rho, wrap_pi(azimuth_rad - a));
    const Mat2 cov = j * Eigen::Vector2d(var_length, var_azimuth).asDiagonal() * j.transpose() +
                     floor_var * Mat2::Identity();
    const Mat2 w = cov.inverse();
    return {0.5 * (w + w.transpose()), j * r, rho, a};
  }
};

void check(const std::vector<Step>& steps, const std::vector<KnownPoint>& known) {
  const int n = static_cast<int>(steps.size());
  for (std::size_t k = 0; k < known.size(); ++k) {
    const KnownPoint& p = known[k];
    const std::string which = "adjustment: known point " + std::to_string(k);
    if (p.after_step < -1 || p.after_step >= n)
      throw std::invalid_argument(which + ": after_step " + std::to_string(p.after_step) +
                                  " outside [-1, " + std::to_string(n - 1) + "]");
    if (!std::isfinite(p.sigma_m) || p.sigma_m < 0)
      throw std::invalid_argument(which + ": sigma_m must be finite and >= 0, got " +
                                  std::to_string(p.sigma_m));
    if (!std::isfinite(p.e_m) || !std::isfinite(p.n_m))
      throw std::invalid_argument(which + ": coordinates must be finite");
  }
}

std::vector<StepObservation> step_observations(const std::vector<Step>& steps,
                                               const AdjustmentSettings& settings) {
  std::vector<StepObservation> obs(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Step& s = steps[i];
    const double sd = std::max(s.sigma_length_m, settings.sigma_length_floor_m);
    const double sa = std::max(s.sigma_azimuth_deg * kDeg, settings.sigma_azimuth_floor_rad);
    obs[i] = {s.length_m, s.azimuth_deg * kDeg, sd * sd, sa * sa};
  }
  return obs;
}

std::size_t summit_of(const KnownPoint& p) {
  return static_cast<std::size_t>(p.after_step + 1);
}

// The observed traverse (seed §5), translated onto the most precise known point.
std::vector<Vec2> observed_summits(const std::vector<StepObservation>& obs, double e0, double n0,
                                   const std::vector<KnownPoint>& known) {
  const std::size_t n = obs.size();
  std::vector<Vec2> x(n + 1);
  x[0] = Vec2(e0, n0);
  for (std::size_t i = 0; i < n; ++i)
    x[i + 1] =
        x[i] + obs[i].length_m * Vec2(std::sin(obs[i].azimuth_rad), std::cos(obs[i].azimuth_rad));
  const KnownPoint& anchor = *std::min_element(
      known.begin(), known.end(),
      [](const KnownPoint& a, const KnownPoint& b) { return a.sigma_m < b.sigma_m; });
  const Vec2 shift = Vec2(anchor.e_m, anchor.n_m) - x[summit_of(anchor)];
  if (shift.x() != 0 || shift.y() != 0)
    for (Vec2& xi : x) xi += shift;
  return x;
}

// Every observation of the traverse: its steps and its known points.
struct Observations {
  const std::vector<StepObservation>& steps;
  const std::vector<KnownPoint>& known;
  const AdjustmentSettings& settings;

  double weight_of(const KnownPoint& p) const {
    const double s = std::max(p.sigma_m, settings.sigma_known_floor_m);
    return 1.0 / (s * s);
  }

  // The normal equations for a correction of the summits, linearised at x.
  ChainNormals normals(const std::vector<Vec2>& x, double* chi_square) const {
    const double floor_var = settings.displacement_floor_m * settings.displacement_floor_m;
    ChainNormals ne(steps.size() + 1);
    double chi = 0;
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const auto lin = steps[i].linearise(x[i + 1] - x[i], floor_var);
      ne.add_step(i, lin.weight, lin.misfit);
      chi += lin.misfit.dot(lin.weight * lin.misfit);
    }
    for (const KnownPoint& p : known) {
      const Vec2 misfit = Vec2(p.e_m, p.n_m) - x[summit_of(p)];
      ne.add_point(summit_of(p), weight_of(p), misfit);
      chi += weight_of(p) * misfit.squaredNorm();
    }
    ne.factor();
    if (chi_square) *chi_square = chi;
    return ne;
  }
};

// Gauss–Newton from x until no summit moves more than the tolerance; the iterations run.
int gauss_newton(const Observations& o, std::vector<Vec2>& x) {
  int iterations = 0;
  for (int it = 0; it < o.settings.max_iterations; ++it) {
    const std::vector<Vec2> dx = o.normals(x, nullptr).solve();
    double largest = 0;
    for (std::size_t j = 0; j < x.size(); ++j) {
      x[j] += dx[j];
      largest = std::max(largest, dx[j].cwiseAbs().maxCoeff());
    }
    iterations = it + 1;
    if (largest < o.settings.tolerance_m) break;
  }
  return iterations;
}

void report_summits(const std::vector<Vec2>& x, const std::vector<Mat2>& cov,
                    AdjustmentResult& out) {
  out.e.resize(x.size());
  out.n.resize(x.size());
  out.var_e.resize(x.size());
  out.var_n.resize(x.size());
  out.cov_en.resize(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) {
    out.e[j] = x[j].x();
    out.n[j] = x[j].y();
    out.var_e[j] = cov[j](0, 0);
    out.var_n[j] = cov[j](1, 1);
    out.cov_en[j] = cov[j](0, 1);
  }
}

// The steps between the adjusted summits, each azimuth on its observation's branch.
void report_steps(const std::vector<Vec2>& x, const std::vector<StepObservation>& obs,
                  AdjustmentResult& out) {
  out.length_m.resize(obs.size());
  out.azimuth_rad.resize(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const Vec2 d = x[i + 1] - x[i];
    out.length_m[i] = d.norm();
    const double a = std::atan2(d.x(), d.y());
    out.azimuth_rad[i] = obs[i].azimuth_rad + wrap_pi(a - obs[i].azimuth_rad);
  }
}

void report_residuals(const std::vector<Vec2>& x, const std::vector<KnownPoint>& known,
                      AdjustmentResult& out) {
  for (const KnownPoint& p : known) {
    const Vec2 r = x[summit_of(p)] - Vec2(p.e_m, p.n_m);
    out.residual_e_m.push_back(r.x());
    out.residual_n_m.push_back(r.y());
    out.residual_m.push_back(r.norm());
  }
}

}  // namespace

AdjustmentResult adjust_traverse(const std::vector<Step>& steps, double e0, double n0,
                                 const std::vector<KnownPoint>& known_in,
                                 const AdjustmentSettings& settings) {
  check(steps, known_in);
  std::vector<KnownPoint> known = known_in;
  if (known.empty()) known.push_back({-1, e0, n0, 0.0});  // nothing known: hold the start
  const std::vector<StepObservation> obs = step_observations(steps, settings);
  const Observations observations{obs, known, settings};
  std::vector<Vec2> x = observed_summits(obs, e0, n0, known);

  AdjustmentResult out;
  out.redundancy = 2 * static_cast<int>(known.size()) - 2;
  // With no redundancy the translated traverse already fits every observation.
  if (out.redundancy > 0) out.iterations = gauss_newton(observations, x);

  // Posterior covariance and the residuals, at the solution.
  const ChainNormals ne = observations.normals(x, &out.chi_square);
  out.variance_factor = out.redundancy > 0 ? out.chi_square / out.redundancy : 1.0;
  report_summits(x, ne.inverse_diagonal(), out);
  report_steps(x, obs, out);
  report_residuals(x, known_in, out);
  return out;
}

void apply_adjusted_summits(std::vector<Step>& steps, const AdjustmentResult& result) {
  const std::size_t n = std::min(steps.size(), result.length_m.size());
  for (std::size_t i = 0; i < n; ++i) {
    Step& s = steps[i];
    s.e_m = result.e[i + 1];
    s.n_m = result.n[i + 1];
    s.var_e = result.var_e[i + 1];
    s.var_n = result.var_n[i + 1];
    s.cov_en = result.cov_en[i + 1];
  }
}

void apply_adjustment(std::vector<Step>& steps, const AdjustmentResult& result) {
  apply_adjusted_summits(steps, result);
  const std::size_t n = std::min(steps.size(), result.length_m.size());
  for (std::size_t i = 0; i < n; ++i) {
    steps[i].length_m = result.length_m[i];
    steps[i].azimuth_deg = result.azimuth_rad[i] / kDeg;
  }
}

}  // namespace traverse::engine
