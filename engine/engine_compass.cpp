// The compass pipeline (seed §3–§4.1): the hard- and soft-iron fits, tilt compensation (Eq. 1),
// the azimuth (Eq. 2) and its σ (Eq. 4), the history the steps look back into, and the tests
// that tell a usable compass from a disturbed one.
#include <algorithm>
#include <cmath>

#include "engine/angle.hpp"
#include "engine/engine_impl.hpp"

namespace traverse::engine {

namespace {

constexpr double kHistorySeconds = 12.0;
constexpr std::size_t kHistoryMax = 8192;

// The compass's error on one step, once calibrated: indoors it is dominated by slowly varying
// local fields the disturbance tests do not catch, so one step's compass is weak evidence and
// the heading filter averages many (tuned on the IPIN 2023 recordings: 15° per step, 40° before any
// calibration).
constexpr double kCompassSigmaCalibratedDeg = 15.0;
constexpr double kCompassSigmaUncalibratedDeg = 40.0;
// The compass error shared by many steps (heading_filter.hpp), modelled once the fitted field's
// strength is this far off the World Magnetic Model's. The IPIN 2023 museum's is 22–40 µT against
// 49 (tuned there; docs/tuning.md). The simulator's field is the Earth's.
constexpr double kAnomalousFieldShare = 0.15;
constexpr double kSharedCompassErrorSigmaDeg = 10.0;
// Attitude errors from gravity sensing while walking, for Eq. 4.
constexpr double kAttitudeSigmaWithGyroDeg = 1.5;
constexpr double kAttitudeSigmaAccelOnlyDeg = 3.0;
// The 4-parameter horizontal fit takes samples only while the device's tilt holds still.
constexpr double kSteadyTiltRateRadS = 0.3;
// The compass–gyroscope comparison: an innovation beyond this many σ is a disturbance.
constexpr double kRateGateSigma = 3.0;
constexpr double kRateGateFloorDeg = 15.0;
constexpr int kRateLockoutSteps =
    50;  // ≈ 30 m of walking: a compass consistently off that long is rare
// A collector whose cells cover this much and still fit no sphere, this many times in a row,
// started from a stale field.
constexpr double kRestartCoverage = 0.35;
constexpr int kRestartAfterFailures = 3;

}  // namespace

void Engine::Impl::on_mag(double t, Vec3 raw) {
  if (!ensure_body()) return;
  Compass& c = compass;
  // Eq. 4 varies slowly with azimuth, dip and pitch: evaluated on every fourth sample.
  const bool collect = (c.samples++ & 3) == 0;
  if (!c.stored) {
    c.iron_collector.add(raw);
    maybe_fit(t);
  }
  const Vec3 m = c.iron ? c.iron->apply(raw) : raw;
  const AttitudeTrig att = attitude_trig_from_gravity(body->to_body(gravity.up));
  const Vec3 mb = body->to_body(m);
  const Vec3 levelled = level(mb, att);  // Eq. 1 (its z: the vertical component)
  HorizontalField h = horizontal_of(levelled);
  if (!c.iron) {
    // The 4-parameter model holds for a unit whose attitude stays put (seed §3: worn vertical
    // at the belt) while it turns about the vertical: samples taken while the device is being
    // tilted (a calibration gesture, handling) would bend its ellipse.
    if (gyro_azimuth.tilt_rate_rad_s < kSteadyTiltRateRadS) c.horizontal_collector.add(h);
    if (c.horizontal) h = c.horizontal->apply(h);
  }
  HistoryEntry e{t, gyro_azimuth.psi};
  e.compass = true;
  const double dip = dip_of(levelled);
  // Eq. 2 as a unit vector (cos α, sin α) = (Hx, −Hy)/H: the step's mean azimuth is taken on
  // the circle, so no angle is needed per sample. Turned by the declination and misalignment,
  // then by −ψ_g.
  const double hn = std::sqrt(h.x * h.x + h.y * h.y);
  if (!(hn > 0)) return;
  const double ca = h.x / hn, sa_ = -h.y / hn;
  const double c1 = ca * c.cos_offset - sa_ * c.sin_offset;
  const double s1 = sa_ * c.cos_offset + ca * c.sin_offset;
  const double cg = gyro_azimuth.cos_psi, sg = gyro_azimuth.sin_psi;
  e.rc = c1 * cg + s1 * sg;
  e.rs = s1 * cg - c1 * sg;
  if (collect) {
    const double alpha = magnetic_azimuth(h);
    const bool calibrated = c.iron || c.horizontal;
    const double sa =
        (gravity.gyro_seen ? kAttitudeSigmaWithGyroDeg : kAttitudeSigmaAccelOnlyDeg) * kDeg;
    const double floor =
        (calibrated ? kCompassSigmaCalibratedDeg : kCompassSigmaUncalibratedDeg) * kDeg;
    c.sigma = std::hypot(azimuth_sigma(sa, sa, alpha, dip, att.angles().pitch), floor);
  }
  e.sigma_compass = c.sigma;
  e.dip_deg = dip / kDeg;
  e.magnitude_ut = norm(m);
  remember(e);
}

void Engine::Impl::maybe_fit(double t) {
  Compass& c = compass;
  if (t < c.next_fit_t) return;
  c.next_fit_t = t + 1.0;
  const double cov = c.iron_collector.coverage();
  if (!c.iron || (c.iron->model == IronModel::sphere && cov > c.fitted_coverage + 0.05) ||
      (c.iron->model == IronModel::ellipsoid && cov > c.fitted_coverage + 0.1)) {
    // The sphere's radius is fitted, not taken from the World Magnetic Model: indoors the
    // field's strength is rarely the Earth's, and the disturbance tests want real µT.
    if (auto fit = c.iron_collector.fit()) {
      c.iron = fit;
      c.fitted_coverage = cov;
      c.failed_fits = 0;
      judge_field(fit->field_ut);
    } else if (!c.iron && cov >= kRestartCoverage && ++c.failed_fits >= kRestartAfterFailures) {
      // Cells that cover this much and still fit no sphere, even with the worst quarter set
      // aside, disagree with each other: the start was stale (Android's own calibration
      // settling: IPIN 2023 trial 23 rep03 reads 960 µT in its first seconds). Start again.
      c.iron_collector = MagCalibrationCollector();
      c.failed_fits = 0;
      ++sum.mag_calibration_restarts;
    }
  }
  if (!c.iron && !c.horizontal) {
    if (auto hc = c.horizontal_collector.fit()) c.horizontal = hc;
  }
}

// A field whose strength is far from the Earth's is bent by the structure around it, and bent
// alike for many steps: from then on the compass's shared error is part of the heading model.
void Engine::Impl::judge_field(double field_ut) {
  if (sum.shared_compass_error || !config.field_strength_ut) return;
  if (std::abs(field_ut / *config.field_strength_ut - 1) <= kAnomalousFieldShare) return;
  heading.add_compass_error(kSharedCompassErrorSigmaDeg * kDeg);
  sum.shared_compass_error = true;
}

void Engine::Impl::remember(const HistoryEntry& e) {
  history.push_back(e);
  while (!history.empty() &&
         (history.size() > kHistoryMax || history.front().t < e.t - kHistorySeconds))
    history.pop_front();
}

Window Engine::Impl::window(double t0, double t1) const {
  Window w;
  double sum_psi_g = 0, rc = 0, rs = 0, sum_sigma = 0;
  int n = 0;
  for (std::size_t i = 0; i < history.size() && history.from_back(i).t >= t0; ++i) {
    const HistoryEntry* it = &history.from_back(i);
    if (it->t > t1) continue;
    sum_psi_g += it->psi_gyro;
    ++n;
    if (it->compass) {
      rc += it->rc;
      rs += it->rs;
      sum_sigma += it->sigma_compass;
      w.mag.add(it->magnitude_ut, it->dip_deg);
      ++w.compass_samples;
    }
  }
  w.psi_g = n > 0 ? sum_psi_g / n : gyro_azimuth.psi;
  if (w.compass_samples > 0) {
    w.z = std::atan2(rs, rc);
    w.sigma_z = sum_sigma / w.compass_samples;
  }
  return w;
}

// The gyro azimuth at t, from the recent history (the newest entry at or before t).
double Engine::Impl::psi_at(double t) const {
  for (std::size_t i = 0; i < history.size(); ++i)
    if (history.from_back(i).t <= t) return history.from_back(i).psi_gyro;
  return history.empty() ? gyro_azimuth.psi : history.front().psi_gyro;
}

// The compass–gyroscope comparison and the disturbance tests; true if the compass is usable.
bool Engine::Impl::compass_usable(const Window& w) {
  bool rate_disagrees = false;
  if (gravity.gyro_seen && heading.initialised) {
    const double gate =
        std::max(kRateGateSigma * heading.innovation_sigma(w.sigma_z), kRateGateFloorDeg * kDeg);
    rate_disagrees = std::abs(heading.innovation(w.z)) > gate;
  }
  const bool disturbed = disturbance.update(w.mag, rate_disagrees);
  // A field that stays clean while only the rate test keeps failing means the filter, not the
  // compass, has gone wrong (a wrong bias, a missed turn): after a few such steps the filter is
  // told it is that uncertain, and the compass is heard again.
  int& run = compass.rate_only_run;
  run = rate_disagrees && !disturbance.field_disturbed ? run + 1 : 0;
  if (run >= kRateLockoutSteps) {
    const double v = heading.innovation(w.z);
    heading.add_offset_variance(v * v);
    disturbance.clear();
    run = 0;
    return true;
  }
  return !disturbed;
}

}  // namespace traverse::engine
