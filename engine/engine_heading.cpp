// The heading decision at a step (seed §4): the compass and the gyroscope covering for each
// other through the heading filter, the building's grid where it is known, and the last good
// azimuth held where neither can speak.
#include <cmath>
#include <numbers>

#include "engine/angle.hpp"
#include "engine/engine_impl.hpp"

namespace traverse::engine {

namespace {

// Heading error per radian turned about horizontal axes: sin of the attitude's error with the
// gyroscope (1.5°, as Eq. 4 takes it); and the gyroscope scale factor's uncertainty (seed
// §4.2: ~1 %).
constexpr double kTiltLeak = 0.026;
constexpr double kScaleFactorSigma = 0.01;

}  // namespace

HeadingDecision Engine::Impl::decide_heading(const Window& w, double dt, HeadingRecord& rec) {
  HeadingDecision d;
  d.sigma_rad = std::numbers::pi;
  const double psi_g = w.psi_g;
  const bool have_gyro = gravity.gyro_seen;
  if (w.compass_samples > 0) {
    const double z = w.z, sz = w.sigma_z;
    if (have_gyro && heading.initialised) predict_heading(dt);
    record_prediction(rec, dt);
    d.disturbed = !compass_usable(w);
    if (have_gyro) {
      if (!heading.initialised) {
        heading.initialise(z, sz, gyro_bias.known);
        gyro_azimuth.alignment = heading.o;
        d.source = AzimuthSource::compass;
      } else if (!d.disturbed) {
        heading.update(z, sz);
        d.source = AzimuthSource::fused;
      } else {
        d.source = AzimuthSource::gyro;
      }
      align_to_grid(psi_g);
      d.azimuth_rad = psi_g + heading.o;
      d.sigma_rad = heading.sigma_offset();
    } else if (!d.disturbed || !std::isfinite(last_good_azimuth)) {
      d.azimuth_rad = z;  // ψ_g ≡ 0 without a gyroscope
      d.sigma_rad = sz;
      d.source = AzimuthSource::compass;
      last_good_azimuth = d.azimuth_rad;
      last_good_sigma = d.sigma_rad;
    } else {
      d.azimuth_rad = last_good_azimuth;  // seed §4.1: hold the last good azimuth
      d.sigma_rad = last_good_sigma;
      d.source = AzimuthSource::held;
    }
  } else if (have_gyro) {
    if (!heading.initialised) {
      heading.initialise(0, std::numbers::pi, gyro_bias.known);
      // No compass: north is what the GNSS baselines say, whatever it is.
      if (gnss.adaptation.counts().heading_updates == 0) gnss.adaptation.heading_unknown();
      gyro_azimuth.alignment = heading.o;
    }
    predict_heading(dt);
    record_prediction(rec, dt);
    align_to_grid(psi_g);
    d.azimuth_rad = psi_g + heading.o;
    d.sigma_rad = std::min(heading.sigma_offset(), std::numbers::pi);
    d.source = AzimuthSource::gyro;
  }
  return d;
}

// A straight step near a grid direction: the grid measures the walking azimuth, i.e. the
// filter's offset o = α − ψ_g − misalignment.
bool Engine::Impl::align_to_grid(double psi_g) {
  if (!grid.known()) return false;
  const auto& gs = grid.settings;
  if (!straight_walk.update(psi_g, gs.straight_steps, gs.straight_deg * kDeg)) return false;
  const auto g = grid.snap(psi_g + heading.o + misalignment_rad);
  if (!g) return false;
  heading.update_offset(wrap_pi(*g - psi_g - misalignment_rad), gs.sigma_deg * kDeg);
  ++grid.aligned_steps;
  return true;
}

void Engine::Impl::record_prediction(HeadingRecord& rec, double dt) {
  if (!heading.initialised) return;
  rec.dt = dt;
  rec.phi = heading.compass_error_decay(last_ground_m);
  heading.save(rec.o_pred, rec.b_pred, rec.c_pred, rec.p_pred);
  rec_predicted = true;
}

// The compass error decorrelates with the ground covered since the previous step: the
// previous step's length stands for this one's, which is not known yet.
void Engine::Impl::predict_heading(double dt) {
  heading.predict(dt, last_ground_m);
  GyroAzimuth& g = gyro_azimuth;
  const double tilt = kTiltLeak * (g.tilt_total_rad - g.tilt_predicted_rad);
  const double scale = kScaleFactorSigma * g.vertical_rotation_rad;
  heading.add_offset_variance(tilt * tilt + scale * scale);
  g.tilt_predicted_rad = g.tilt_total_rad;
  g.vertical_rotation_rad = 0;
}

}  // namespace traverse::engine
