#pragma once
// Reconstructions against the simulator's truth, shared by the end-to-end tests and the
// benchmarks.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "engine/engine.hpp"
#include "engine/local_plane.hpp"
#include "sim/simulator.hpp"

namespace traverse::testing {

// The walker's true height above the start at t (the 10 Hz truth path).
inline double true_height(const sim::Truth& truth, double t) {
  if (truth.path.empty()) return 0;
  double u = truth.path.front().u_m;
  for (const auto& p : truth.path) {
    if (p.t > t) break;
    u = p.u_m;
  }
  return u - truth.path.front().u_m;
}

// The true step whose foot strike is nearest t (nullptr: no true step).
inline const sim::TruthStep* nearest_truth_step(const sim::Truth& truth, double t) {
  const sim::TruthStep* best = nullptr;
  for (const auto& ts : truth.steps)
    if (!best || std::abs(ts.t - t) < std::abs(best->t - t)) best = &ts;
  return best;
}

// Mean |azimuth error| of the reconstructed steps in [t0, t1] against the true steps, matched by
// time (both in time order); `count` receives the number of steps compared.
inline double mean_azimuth_error(const engine::Reconstruction& r, const sim::Truth& truth,
                                 double t0, double t1 = std::numeric_limits<double>::infinity(),
                                 int* count = nullptr) {
  double sum = 0;
  int n = 0;
  std::size_t j = 0;
  for (const auto& s : r.steps) {
    while (j + 1 < truth.steps.size() &&
           std::abs(truth.steps[j + 1].t - s.t) < std::abs(truth.steps[j].t - s.t))
      ++j;
    if (s.t < t0 || s.t > t1 || truth.steps.empty()) continue;
    sum += std::abs(std::remainder(s.azimuth_deg - truth.steps[j].azimuth_deg, 360.0));
    ++n;
  }
  if (count) *count = n;
  return n ? sum / n : NAN;
}

// The truth (walker on the ground) at t, linear between the 10 Hz samples.
inline std::pair<double, double> true_position(const sim::Truth& truth, double t) {
  const auto& p = truth.path;
  if (p.empty()) return {NAN, NAN};
  if (t <= p.front().t) return {p.front().e_m, p.front().n_m};
  for (std::size_t i = 1; i < p.size(); ++i)
    if (p[i].t >= t) {
      const double w = (t - p[i - 1].t) / (p[i].t - p[i - 1].t);
      return {p[i - 1].e_m + w * (p[i].e_m - p[i - 1].e_m),
              p[i - 1].n_m + w * (p[i].n_m - p[i - 1].n_m)};
    }
  return {p.back().e_m, p.back().n_m};
}

// Issue 27's GNSS measure: at every fix's time within the walk (first to last step), the
// trajectory (the steps' positions, linear between them) and the fix against the truth, in the
// simulator's frame (east/north of its start).
struct GnssComparison {
  int fixes = 0;
  double rms_trajectory_m = NAN, rms_fixes_m = NAN;
  double ratio() const { return rms_trajectory_m / rms_fixes_m; }
};

inline GnssComparison compare_at_fixes(const engine::Reconstruction& r,
                                       const sim::Simulation& sim) {
  GnssComparison c;
  const engine::Anchor& a = r.summary.anchor;
  if (r.steps.size() < 2 || a.kind == engine::Anchor::Kind::none) return c;
  const engine::LocalPlane plane(sim.truth.lat0, sim.truth.lon0);
  // Traverse coordinates to the simulator's: the anchor is at its geodetic position.
  const double de = plane.east(a.lon) - a.e_m, dn = plane.north(a.lat) - a.n_m;
  const auto& g = sim.session.gnss;
  double traj = 0, fixes = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < g.t.size(); ++i) {
    const double t = g.t[i];
    if (t < r.steps.front().t || t > r.steps.back().t) continue;
    while (j + 2 < r.steps.size() && r.steps[j + 1].t < t) ++j;
    const engine::Step &s0 = r.steps[j], &s1 = r.steps[j + 1];
    const double w = s1.t > s0.t ? std::clamp((t - s0.t) / (s1.t - s0.t), 0.0, 1.0) : 1.0;
    const double e = de + s0.e_m + w * (s1.e_m - s0.e_m), n = dn + s0.n_m + w * (s1.n_m - s0.n_m);
    const auto [te, tn] = true_position(sim.truth, t);
    traj += (e - te) * (e - te) + (n - tn) * (n - tn);
    const double fe = plane.east(g.lon[i]) - te, fn = plane.north(g.lat[i]) - tn;
    fixes += fe * fe + fn * fn;
    ++c.fixes;
  }
  if (c.fixes == 0) return c;
  c.rms_trajectory_m = std::sqrt(traj / c.fixes);
  c.rms_fixes_m = std::sqrt(fixes / c.fixes);
  return c;
}

}  // namespace traverse::testing
