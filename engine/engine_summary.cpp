// What the walk's summary reports: the estimators' final state, the sources of each input and
// the issues found on the way.
#include "engine/angle.hpp"
#include "engine/engine_impl.hpp"

namespace traverse::engine {

EngineSummary Engine::Impl::summary() const {
  EngineSummary s = sum;
  s.duration_s = std::isfinite(s.t_first) ? s.t_last - s.t_first : 0;
  s.gyro_bias_rad_s = gyro_bias.bias;
  s.gyro_bias_source = gyro_bias.known ? gyro_bias.from_stored ? "stored" : "still period"
                       : config.gyroscope_bias_removed ? "removed by the OS"
                                                       : "none";
  s.still_periods = gyro_bias.still_periods;
  s.heading_bias_residual_deg_s = heading.b / kDeg;
  s.iron = compass.iron;
  s.horizontal = compass.horizontal;
  s.mag_calibration = compass.stored ? "stored"
                      : compass.iron
                          ? (compass.iron->model == IronModel::ellipsoid ? "ellipsoid" : "sphere")
                      : compass.horizontal ? "horizontal"
                                           : "none";
  s.mag_coverage = compass.iron_collector.coverage();
  s.wmm_field_ut = config.field_strength_ut.value_or(kNaN);
  s.wmm_dip_deg = config.field_dip_deg.value_or(kNaN);
  s.declination_deg = compass.declination_rad / kDeg;
  s.misalignment_deg = misalignment_rad / kDeg;
  if (const auto m = misalignment.estimate_rad()) s.misalignment_estimate_deg = *m / kDeg;
  s.misalignment_axis_ratio = misalignment.estimate_rad() ? misalignment.axis_ratio() : 0;
  s.step_model = step_model;
  if (sum.step_model_adapted) s.step_model_source = StepModelSource::adapted_to_gnss;
  {
    const auto c = gnss.adaptation.counts();
    s.step_model_updates = c.length_updates;
    s.heading_offset_updates = c.heading_updates;
    if (c.heading_updates > 0) {
      s.gnss_heading_offset_deg = gnss.adaptation.heading_offset_rad() / kDeg;
      s.gnss_heading_offset_sigma_deg = gnss.adaptation.heading_offset_sigma_rad() / kDeg;
      s.gnss_heading_drift_deg_s = gnss.adaptation.heading_drift_rad_s() / kDeg;
      s.gnss_heading_drift_sigma_deg_s = gnss.adaptation.heading_drift_sigma_rad_s() / kDeg;
    }
  }
  s.barometer = altitude.has_barometer();
  s.storey_height_m = altitude.settings.storey_m;
  s.start_height_m = altitude.start_height_m();
  if (grid.known()) s.grid_azimuth_deg = grid.azimuth_rad / kDeg;
  s.grid_aligned_steps = grid.aligned_steps;
  s.grid_learnt_sessions = config.grid_learnt_sessions;
  s.anchor = anchor;
  for (const auto& v : merge.validators) {
    s.issues.insert(s.issues.end(), v.issues().begin(), v.issues().end());
  }
  s.issues.insert(s.issues.end(), late_issues.begin(), late_issues.end());
  // Steps need only the accelerometer, their direction a gyroscope or a compass (seed §4):
  // say so when the azimuths measure nothing, or nothing about north.
  const bool gyro = merge.validators[Sensor::gyroscope].accepted() > 0;
  const bool magnetometer = merge.validators[Sensor::magnetometer].accepted() > 0;
  if (s.steps > 0 && !gyro && !magnetometer)
    s.issues.push_back({Severity::warning, "gyroscope", 0, "", 0, "no_heading",
                        "no gyroscope and no magnetometer: the direction of the walk is not "
                        "known; every step holds azimuth 0 (σ 180°), its length is measured",
                        1});
  else if (s.steps > 0 && !magnetometer && gnss.adaptation.counts().heading_updates == 0)
    s.issues.push_back({Severity::warning, "magnetometer", 0, "", 0, "no_north",
                        "no magnetometer and no GNSS baseline: the azimuths are the "
                        "gyroscope's turns from an assumed 0° at the start; the walk's shape is "
                        "measured, not its orientation",
                        1});
  for (const Sensor imu : kImu) s.samples[imu] = merge.validators[imu].accepted() - merge.late[imu];
  s.samples[Sensor::barometer] = merge.validators[Sensor::barometer].accepted();
  return s;
}

}  // namespace traverse::engine
