#include "engine/gnss_smoother.hpp"

#include "engine/angle.hpp"
#include "engine/gnss_correlation.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace traverse::engine {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
enum : int { kOe = 0, kOn = 1, kScale = 2, kHeading = 3, kBe = 4, kBn = 5 };

// A time at which the state is estimated: a step's end or a measurement's time, with DR there.
struct Node {
  double t = 0, e = 0, n = 0;  // DR: the chained steps
  int step = -1;               // the step ending here
  int measurement = -1;
};

// DR at time t: summits before and after each step, linear within the step's own duration,
// standing still between steps.
struct DeadReckoning {
  std::vector<double> start_t, end_t, e, n;  // e/n: summits, one more than steps

  explicit DeadReckoning(const std::vector<Step>& steps) : e{0}, n{0} {
    for (std::size_t j = 0; j < steps.size(); ++j) {
      const Step& s = steps[j];
      const double duration = s.frequency_hz > 0 ? 1.0 / s.frequency_hz : 0.5;  // 2 Hz: a walk
      const double begin = std::max(s.t - duration, j > 0 ? end_t.back() : -INFINITY);
      start_t.push_back(begin);
      end_t.push_back(s.t);
      const double a = s.azimuth_deg * kDeg;
      e.push_back(e.back() + s.length_m * std::sin(a));
      n.push_back(n.back() + s.length_m * std::cos(a));
    }
  }

  std::pair<double, double> at(double t) const {
    const auto it = std::lower_bound(end_t.begin(), end_t.end(), t);
    const std::size_t j = static_cast<std::size_t>(it - end_t.begin());  // first step ending ≥ t
    if (j >= end_t.size()) return {e.back(), n.back()};
    const double span = end_t[j] - start_t[j];
    const double w = span > 0 ? std::clamp((t - start_t[j]) / span, 0.0, 1.0) : 1.0;
    return {e[j] + w * (e[j + 1] - e[j]), n[j] + w * (n[j + 1] - n[j])};
  }
};

// The receiver's error correlation time (gnss_correlation.hpp) from every pair of consecutive
// fixes.
double fix_correlation_s(const std::vector<OffsetMeasurement>& m, const DeadReckoning& dr,
                         const GnssSmootherSettings& settings) {
  FixCorrelation c;
  const OffsetMeasurement* last = nullptr;
  for (const OffsetMeasurement& f : m) {
    if (!f.fix) continue;
    if (last) {
      const auto [e1, n1] = dr.at(last->t);
      const auto [e2, n2] = dr.at(f.t);
      c.add(f.t - last->t, (f.e_m - e2) - (last->e_m - e1), (f.n_m - n2) - (last->n_m - n1),
            last->sigma_m, f.sigma_m);
    }
    last = &f;
  }
  if (static_cast<int>(c.pairs()) < settings.min_fix_pairs)
    return settings.default_fix_correlation_s;
  return c.tau_s();
}

// Nodes in time order: the start, then every step's end and every measurement (sorted).
std::vector<Node> make_nodes(const DeadReckoning& dr, const std::vector<OffsetMeasurement>& m) {
  std::vector<Node> nodes;
  nodes.push_back({dr.start_t.front(), 0, 0, -1, -1});
  std::size_t j = 0, k = 0;
  while (j < dr.end_t.size() || k < m.size()) {
    if (k < m.size() && (j >= dr.end_t.size() || m[k].t < dr.end_t[j])) {
      const auto [e, n] = dr.at(m[k].t);
      nodes.push_back({std::max(m[k].t, nodes.back().t), e, n, -1, static_cast<int>(k)});
      ++k;
    } else {
      nodes.push_back({dr.end_t[j], dr.e[j + 1], dr.n[j + 1], static_cast<int>(j), -1});
      ++j;
    }
  }
  return nodes;
}

// The model's constants for one walk, and the prior at its start.
struct Model {
  double white_per_m = 0;  // the steps' own white part: σ_d² per metre walked
  double floor2 = 0;
  double tau_s = 0;  // the receiver's error correlation time
  const GnssSmootherSettings* settings = nullptr;
  Vec6 x0 = Vec6::Zero();
  Mat6 p0 = Mat6::Zero();
  double sigma_f0 = 0;
  double heading_var = 0;  // the heading filter's: the steps' mean σ_α²
};

struct Smoothed {
  std::vector<Vec6> x;
  std::vector<Mat6> p;
};

// One forward Kalman pass and the Rauch–Tung–Striebel pass back, with the measurements in `use`.
Smoothed smooth(const std::vector<Node>& nodes, const std::vector<OffsetMeasurement>& m,
                const std::vector<bool>& use, const Model& model) {
  const GnssSmootherSettings& settings = *model.settings;
  const std::size_t count = nodes.size();
  Vec6 x = model.x0;
  Mat6 p = model.p0;
  double sigma_f = model.sigma_f0;
  std::vector<Vec6> x_pred(count), x_filt(count);
  std::vector<Mat6> p_pred(count), p_filt(count), f_of(count, Mat6::Identity());
  for (std::size_t i = 0; i < count; ++i) {
    const Node& node = nodes[i];
    if (i > 0) {
      const Node& prev = nodes[i - 1];
      const double de = node.e - prev.e, dn = node.n - prev.n, dist = std::hypot(de, dn);
      const double dt = std::max(0.0, node.t - prev.t);
      const double rho = std::exp(-dt / std::max(model.tau_s, 1e-6));  // 1 for τ = ∞
      Mat6& f = f_of[i];
      f(kOe, kScale) = de;
      f(kOe, kHeading) = dn;
      f(kOn, kScale) = dn;
      f(kOn, kHeading) = -de;
      f(kBe, kBe) = f(kBn, kBn) = rho;
      Mat6 q = Mat6::Zero();
      q(kOe, kOe) = q(kOn, kOn) = model.white_per_m * dist;
      q(kScale, kScale) = settings.scale_walk_per_m * dist;
      q(kHeading, kHeading) = settings.heading_walk_rad2_per_m * dist;
      q(kBe, kBe) = q(kBn, kBn) = sigma_f * sigma_f * (1 - rho * rho);
      x = f * x;
      p = f * p * f.transpose() + q;
    }
    x_pred[i] = x;
    p_pred[i] = p;
    if (node.measurement >= 0 && use[static_cast<std::size_t>(node.measurement)]) {
      const OffsetMeasurement& z = m[static_cast<std::size_t>(node.measurement)];
      Eigen::Matrix<double, 2, 6> h = Eigen::Matrix<double, 2, 6>::Zero();
      h(0, kOe) = h(1, kOn) = 1;
      double r = model.floor2;
      if (z.fix) {
        h(0, kBe) = h(1, kBn) = 1;
        sigma_f = z.sigma_m;  // the receiver's own σ, for the error's wander from here on
      } else {
        r += z.sigma_m * z.sigma_m;
      }
      const Eigen::Vector2d nu = Eigen::Vector2d(z.e_m - node.e, z.n_m - node.n) - h * x;
      const Eigen::Matrix2d s = h * p * h.transpose() + r * Eigen::Matrix2d::Identity();
      const Eigen::Matrix<double, 6, 2> k = p * h.transpose() * s.inverse();
      x += k * nu;
      const Mat6 ikh = Mat6::Identity() - k * h;
      p = ikh * p * ikh.transpose() + r * k * k.transpose();  // Joseph form
    }
    x_filt[i] = x;
    p_filt[i] = p;
  }
  Smoothed out{x_filt, p_filt};
  for (std::size_t i = count - 1; i-- > 0;) {
    const Mat6 c = p_pred[i + 1].ldlt().solve(f_of[i + 1] * p_filt[i]).transpose();
    out.x[i] = x_filt[i] + c * (out.x[i + 1] - x_pred[i + 1]);
    out.p[i] = p_filt[i] + c * (out.p[i + 1] - p_pred[i + 1]) * c.transpose();
  }
  return out;
}

// Outliers are judged against the whole walk, not the past alone: a forward gate would reject
// the good fixes that follow a divergence of DR (a run of innovations pointing the same way is
// evidence against DR, not against the fixes). A fix whose distance from the smoothed walk (o,
// without its own error b) exceeds the χ²(2) gate against σ_f² + the walk's own variance is
// left out. Returns whether any was.
bool leave_out_outliers(const std::vector<Node>& nodes, const std::vector<OffsetMeasurement>& m,
                        const Smoothed& s, double gate, std::vector<bool>& use) {
  bool changed = false;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const int mi = nodes[i].measurement;
    if (mi < 0 || !use[static_cast<std::size_t>(mi)]) continue;
    const OffsetMeasurement& z = m[static_cast<std::size_t>(mi)];
    if (!z.fix) continue;
    const double re = z.e_m - nodes[i].e - s.x[i](kOe), rn = z.n_m - nodes[i].n - s.x[i](kOn);
    const double var = z.sigma_m * z.sigma_m + 0.5 * (s.p[i](kOe, kOe) + s.p[i](kOn, kOn));
    if ((re * re + rn * rn) / var > gate) {
      use[static_cast<std::size_t>(mi)] = false;
      changed = true;
    }
  }
  return changed;
}

// The walk's constants: the steps' white part per metre, their mean azimuth variance, the first
// fix's σ for the receiver's error before it.
Model make_model(const std::vector<Step>& steps, const std::vector<OffsetMeasurement>& m,
                 const GnssSmootherSettings& settings) {
  Model model;
  model.settings = &settings;
  model.floor2 = settings.measurement_floor_m * settings.measurement_floor_m;
  double var_d = 0, length = 0, var_azimuth = 0;
  for (const Step& s : steps) {
    var_d += s.sigma_length_m * s.sigma_length_m;
    length += s.length_m;
    var_azimuth += std::pow(s.sigma_azimuth_deg * kDeg, 2);
  }
  model.white_per_m = length > 0 ? var_d / length : 0;
  model.heading_var = var_azimuth / static_cast<double>(steps.size());
  for (const OffsetMeasurement& f : m)
    if (f.fix) {
      model.sigma_f0 = f.sigma_m;
      break;
    }
  return model;
}

// The span of the fixes: they are averaged over it only if it holds several of their errors.
double fix_span_s(const std::vector<OffsetMeasurement>& m) {
  double first_fix = INFINITY, last_fix = -INFINITY;
  for (const OffsetMeasurement& f : m)
    if (f.fix) {
      first_fix = std::min(first_fix, f.t);
      last_fix = std::max(last_fix, f.t);
    }
  return last_fix - first_fix;
}

// The prior: the start anywhere near the first measurement (σ 100 m: wider than any fix or known
// point is off), the scale as the step model's spread, the heading unknown or as the heading
// filter said, the receiver's error as its reported accuracy.
void set_prior(Model& model, const DeadReckoning& dr, const OffsetMeasurement& first,
               bool heading_unknown) {
  const GnssSmootherSettings& settings = *model.settings;
  const auto [e0, n0] = dr.at(first.t);
  model.x0 = Vec6::Zero();
  model.x0(kOe) = first.e_m - e0;
  model.x0(kOn) = first.n_m - n0;
  model.p0 = Mat6::Zero();
  model.p0(kOe, kOe) = model.p0(kOn, kOn) = 1e4;
  model.p0(kScale, kScale) = settings.prior_sigma_scale * settings.prior_sigma_scale;
  model.p0(kHeading, kHeading) =
      heading_unknown ? settings.unknown_heading_sigma_rad * settings.unknown_heading_sigma_rad
                      : model.heading_var;
  model.p0(kBe, kBe) = model.p0(kBn, kBn) = model.sigma_f0 * model.sigma_f0;
}

// The next linearisation's DR: every step rotated and scaled by the (k, θ) smoothed at its end.
void rotate_and_scale(std::vector<Step>& dr_steps, const std::vector<Node>& nodes,
                      const Smoothed& s) {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].step < 0) continue;
    Step& st = dr_steps[static_cast<std::size_t>(nodes[i].step)];
    const double scale = 1 + s.x[i](kScale), turn = s.x[i](kHeading);
    st.azimuth_deg += std::atan2(turn, scale) / kDeg;
    st.length_m *= std::hypot(scale, turn);
  }
}

// The last linearisation: smoothed again without the outliers found, until none is.
Smoothed smooth_without_outliers(const std::vector<Node>& nodes,
                                 const std::vector<OffsetMeasurement>& m, std::vector<bool>& use,
                                 const Model& model) {
  Smoothed s = smooth(nodes, m, use, model);
  for (int round = 0; round < model.settings->outlier_rounds &&
                      leave_out_outliers(nodes, m, s, model.settings->gate, use);
       ++round)
    s = smooth(nodes, m, use, model);
  return s;
}

void count_fixes(const std::vector<OffsetMeasurement>& m, const std::vector<bool>& use,
                 GnssSmootherResult& out) {
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m[i].fix) (use[i] ? out.fixes_used : out.fixes_rejected) += 1;
}

// The walk per step: DR at the step's end plus the smoothed offset, with the offset's covariance.
void write_walk(const std::vector<Node>& nodes, const Smoothed& s, std::size_t steps,
                GnssSmootherResult& out) {
  out.e.resize(steps);
  out.n.resize(steps);
  out.var_e.resize(steps);
  out.var_n.resize(steps);
  out.cov_en.resize(steps);
  out.start_e = s.x[0](kOe);
  out.start_n = s.x[0](kOn);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].step < 0) continue;
    const auto j = static_cast<std::size_t>(nodes[i].step);
    out.e[j] = nodes[i].e + s.x[i](kOe);
    out.n[j] = nodes[i].n + s.x[i](kOn);
    out.var_e[j] = s.p[i](kOe, kOe);
    out.var_n[j] = s.p[i](kOn, kOn);
    out.cov_en[j] = s.p[i](kOe, kOn);
  }
}

}  // namespace

GnssSmootherResult smooth_with_gnss(const std::vector<Step>& steps,
                                    std::vector<OffsetMeasurement> measurements,
                                    const GnssSmootherSettings& settings) {
  GnssSmootherResult out;
  if (steps.empty() || measurements.empty()) return out;
  std::stable_sort(
      measurements.begin(), measurements.end(),
      [](const OffsetMeasurement& a, const OffsetMeasurement& b) { return a.t < b.t; });
  Model model = make_model(steps, measurements, settings);
  const double duration = fix_span_s(measurements);
  // Linearised about DR, the model is exact for a constant rotation and scale ((1 + k) I + θ J
  // is one); a large one (an uncalibrated compass: tens of degrees) is found over a few
  // linearisations, each about the walk rotated and scaled by the last one's (k, θ) step by
  // step. The first takes the heading as unknown (the fixes decide it; DR shapes the walk),
  // the later ones as uncertain as the heading filter said.
  std::vector<Step> dr_steps = steps;
  std::vector<bool> use(measurements.size(), true);
  for (int pass = 0; pass < settings.linearisations; ++pass) {
    const DeadReckoning dr(dr_steps);
    if (pass == 0) {
      out.fix_correlation_s = fix_correlation_s(measurements, dr, settings);
      if (!(out.fix_correlation_s * settings.min_correlation_times <= duration)) return out;
    }
    model.tau_s = out.fix_correlation_s;
    const std::vector<Node> nodes = make_nodes(dr, measurements);
    set_prior(model, dr, measurements.front(), pass == 0);
    if (pass + 1 < settings.linearisations) {
      rotate_and_scale(dr_steps, nodes, smooth(nodes, measurements, use, model));
      continue;
    }
    const Smoothed s = smooth_without_outliers(nodes, measurements, use, model);
    count_fixes(measurements, use, out);
    write_walk(nodes, s, steps.size(), out);
  }
  for (const double v : out.e)
    if (!std::isfinite(v)) return out;
  out.ok = !out.e.empty();
  return out;
}

}  // namespace traverse::engine
