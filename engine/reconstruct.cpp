// A whole session through the incremental core: the samples merged in time order, as a live
// device would have sent them, then (post mode) the headings smoothed with the whole walk.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "engine/adjustment.hpp"
#include "engine/altitude_datum.hpp"
#include "engine/engine.hpp"
#include "engine/gnss_smoother.hpp"
#include "engine/heading_smoother.hpp"
#include "engine/local_plane.hpp"
#include "engine/wall_evidence.hpp"

namespace traverse::engine {

EngineConfig config_for(const Session& s) {
  EngineConfig c;
  c.device = s.device;
  c.subject = s.subject;
  c.calibration = s.calibration;
  c.gyroscope_bias_removed = s.gyroscope_bias_removed;
  c.control_points = s.control_points;
  c.t0_unix = s.t0_unix;
  return c;
}

namespace {

// Where the walk began, in traverse coordinates: (0, 0) until the adjustment moves it.
struct Start {
  double e_m = 0, n_m = 0;
};

// After post-processing moved the summits, the traverse coordinates at the anchor's time move
// too: those after the last step before it, or the start's when the anchor precedes every step.
void reanchor(Anchor& a, const std::vector<Step>& steps, Start start = {}) {
  if (a.kind == Anchor::Kind::none) return;
  a.e_m = start.e_m;
  a.n_m = start.n_m;
  a.var_e = a.var_n = a.cov_en = 0;
  for (const auto& s : steps) {
    if (s.t > a.t) break;
    a.e_m = s.e_m;
    a.n_m = s.n_m;
    a.var_e = s.var_e;
    a.var_n = s.var_n;
    a.cov_en = s.cov_en;
  }
}

// A GNSS anchor is one fix among the many the adjustment used: the walk is not pulled back
// through it. Its geodetic position moves with the adjusted walk at its time instead, so that the
// frame the fixes were placed in stays the walk's.
void follow_adjusted_walk(Anchor& a, const std::vector<Step>& steps, Start start) {
  if (a.kind != Anchor::Kind::gnss) return;
  Anchor moved = a;
  reanchor(moved, steps, start);
  const LocalPlane plane(a.lat, a.lon);
  a.lat += (moved.n_m - a.n_m) / plane.m_per_deg_lat;
  a.lon += (moved.e_m - a.e_m) / plane.m_per_deg_lon;
}

// The last step at or before t (−1: none).
int last_step_at_or_before(const std::vector<Step>& steps, double t) {
  const auto it = std::upper_bound(steps.begin(), steps.end(), t,
                                   [](double v, const Step& s) { return v < s.t; });
  return static_cast<int>(it - steps.begin()) - 1;
}

// Seed §5: in post-processing the traverse is adjusted between its known points. With GNSS
// fixes, the smoother (gnss_smoother.hpp) takes them and the control points together, each
// fix's error correlated with the next one's and DR's with itself; with control points alone the
// misclosures are distributed along the path by the steps' covariances (adjustment.hpp). With
// the start alone there is nothing to adjust. A control point the
// real-time pass found the walk cannot have reached (`inconsistent`) is left out, as it was
// there, rather than bending the whole walk to it.
Start adjust_between_known_points(std::vector<Step>& steps, const EngineSummary& summary,
                                  const std::vector<ControlPoint>& control_points,
                                  const std::vector<ScreenedFix>& fixes,
                                  const std::vector<HeadingRecord>& records) {
  const Anchor& a = summary.anchor;
  if (a.kind == Anchor::Kind::none || steps.empty()) return {};
  const LocalPlane plane(a.lat, a.lon);
  std::vector<KnownPoint> known;
  std::vector<OffsetMeasurement> measurements;
  for (std::size_t i = 0; i < control_points.size(); ++i) {
    const ControlPoint& cp = control_points[i];
    if (!std::isfinite(cp.t) || !std::isfinite(cp.lat) || !std::isfinite(cp.lon)) continue;
    bool inconsistent = false;
    for (const auto& issue : summary.issues)
      inconsistent |=
          issue.kind == "inconsistent" && issue.stream == "control_points" && issue.index == i;
    if (inconsistent) continue;
    // The anchor is where the traverse's frame is tied to the ground, as in real time: held
    // hard, its σ is the frame's own uncertainty, not room for the other points to shift it.
    const bool is_anchor =
        a.kind == Anchor::Kind::control_point && cp.t == a.t && cp.lat == a.lat && cp.lon == a.lon;
    known.push_back({last_step_at_or_before(steps, cp.t), a.e_m + plane.east(cp.lon),
                     a.n_m + plane.north(cp.lat), is_anchor ? 0.0 : cp.sigma_m});
    measurements.push_back({cp.t, known.back().e_m, known.back().n_m, known.back().sigma_m, false});
  }
  // Every fix the real-time screening kept, or rejected only against its own dead reckoning
  // (`innovation`: that DR may be the one that diverged); the smoother tests them again
  // against the whole walk. The others (accuracy, duplicates, frozen, jumps, speed) are out.
  int fixes_seen = 0;
  for (const auto& f : fixes) {
    if (!(f.accepted || f.reason == "innovation") || f.fix.t < a.t) continue;
    // Android's accuracy is the radius holding 68 % of fixes: 1.515 σ for a circular normal.
    measurements.push_back({f.fix.t, a.e_m + plane.east(f.fix.lon), a.n_m + plane.north(f.fix.lat),
                            f.fix.h_acc_m / 1.515, true});
    ++fixes_seen;
  }
  if (fixes_seen >= 2) {
    // The walk as the sensors alone saw it: the smoother learns the heading from every fix at
    // once, and a correction real time learnt half-way would be a turn the walker never made.
    std::vector<Step> sensed = steps;
    for (std::size_t i = 0; i < sensed.size() && i < records.size(); ++i)
      sensed[i].azimuth_deg -= records[i].gnss_offset * 180.0 / std::numbers::pi;
    const GnssSmootherResult g = smooth_with_gnss(sensed, measurements);
    if (g.ok) {
      for (std::size_t i = 0; i < steps.size(); ++i) {
        steps[i].e_m = g.e[i];
        steps[i].n_m = g.n[i];
        steps[i].var_e = g.var_e[i];
        steps[i].var_n = g.var_n[i];
        steps[i].cov_en = g.cov_en[i];
      }
      return {g.start_e, g.start_n};
    }
  }
  // Fixes whose errors the walk cannot average (gnss_smoother.hpp: a receiver indoors, its
  // error one slow wander for the whole walk) are known points of the adjustment, σ their
  // reported accuracy. That radius holds 68 % of the fixes, so as a σ per axis it is about 1.5
  // times too large, which stands for the correlation of a receiver's errors over seconds (fewer
  // fixes or a larger σ did worse: docs/tuning.md).
  for (const auto& f : fixes) {
    if (!f.accepted || f.fix.t < a.t) continue;
    const int after = last_step_at_or_before(steps, f.fix.t);
    if (after < 0) continue;
    known.push_back(
        {after, a.e_m + plane.east(f.fix.lon), a.n_m + plane.north(f.fix.lat), f.fix.h_acc_m});
  }
  if (known.size() < 2) return {};
  const AdjustmentResult r = adjust_traverse(steps, 0, 0, known);
  for (const double v : r.e)
    if (!std::isfinite(v)) return {};  // never a half-adjusted walk
  apply_adjusted_summits(steps, r);
  return {r.e[0], r.n[0]};
}

}  // namespace

Reconstruction reconstruct(const Session& s, const EngineConfig& config, Mode mode,
                           std::vector<HeadingRecord>* records_out) {
  EngineConfig ordered = config;
  ordered.time_ordered_input = true;  // merged below
  Engine engine(std::move(ordered));
  Reconstruction r;
  std::vector<HeadingRecord> records;
  // A k-way merge by time: the core sees the samples as a live device would have sent them.
  std::size_t ia = 0, ig = 0, im = 0, ip = 0, in = 0, fed = 0;
  const auto& a = s.accelerometer;
  const auto& g = s.gyroscope;
  const auto& m = s.magnetometer;
  const auto& p = s.barometer;
  const auto& n = s.gnss;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // A non-finite time sorts first, so that the validator sees (and reports) it at once.
  auto at = [](const std::vector<double>& t, std::size_t i) {
    return i >= t.size() ? kInf : std::isfinite(t[i]) ? t[i] : -kInf;
  };
  while (true) {
    const double ta = at(a.t, ia), tg = at(g.t, ig), tm = at(m.t, im), tp = at(p.t, ip),
                 tn = at(n.t, in);
    const double tmin = std::min({ta, tg, tm, tp, tn});
    if (tmin == kInf) break;
    if (ta == tmin) {
      engine.push_accelerometer(a.t[ia], a.x[ia], a.y[ia], a.z[ia]);
      ++ia;
    } else if (tg == tmin) {
      engine.push_gyroscope(g.t[ig], g.x[ig], g.y[ig], g.z[ig]);
      ++ig;
    } else if (tm == tmin) {
      engine.push_magnetometer(m.t[im], m.x[im], m.y[im], m.z[im]);
      ++im;
    } else if (tp == tmin) {
      engine.push_pressure(p.t[ip], p.pressure_hpa[ip]);
      ++ip;
    } else {
      GnssFix fix{n.t[in], n.lat[in], n.lon[in], n.alt[in], n.h_acc_m[in]};
      if (in < n.speed_mps.size()) fix.speed_m_s = n.speed_mps[in];
      engine.push_gnss(fix);
      ++in;
    }
    if ((++fed & 4095) == 0) {
      auto st = engine.take_steps(&records);
      r.steps.insert(r.steps.end(), st.begin(), st.end());
      auto fx = engine.take_fixes();
      r.fixes.insert(r.fixes.end(), fx.begin(), fx.end());
    }
  }
  engine.finish();
  auto st = engine.take_steps(&records);
  r.steps.insert(r.steps.end(), st.begin(), st.end());
  auto fx = engine.take_fixes();
  r.fixes.insert(r.fixes.end(), fx.begin(), fx.end());
  r.summary = engine.summary();
  if (mode == Mode::post) {
    smooth_headings(r.steps, records);
    reanchor(r.summary.anchor, r.steps);
    const Start start =
        adjust_between_known_points(r.steps, r.summary, config.control_points, r.fixes, records);
    follow_adjusted_walk(r.summary.anchor, r.steps, start);
    reanchor(r.summary.anchor, r.steps, start);
    one_altitude_datum(r.steps, r.summary.start_height_m);
  }
  // A walk the grid held would only give the grid back to the walks after it: with a grid
  // learnt from other walks, this walk's own walls come from a second pass without it (else
  // reprocessing a building's sessions would shrink the pool they learn from).
  if (!config.grid_azimuth_deg) {
    r.summary.walls = wall_evidence(r.steps);
  } else if (config.grid_learnt_sessions > 0) {
    EngineConfig own = config;
    own.grid_azimuth_deg.reset();
    own.grid_learnt_sessions = 0;
    r.summary.walls = reconstruct(s, own, mode).summary.walls;
  }
  if (records_out) *records_out = std::move(records);
  return r;
}

}  // namespace traverse::engine
