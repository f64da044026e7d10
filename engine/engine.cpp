// The incremental core: its public face, the per-sample estimators and the step (seed §2–§5).
#include "engine/engine.hpp"

#include <algorithm>
#include <cmath>

#include "engine/angle.hpp"
#include "engine/engine_impl.hpp"

namespace traverse::engine {

namespace {

constexpr double kGravity = 9.80665;
// Walking while holding a phone in front to read it shortens the step by 10–20 % against free
// walking (the seed model is for free walking): the middle of that range.
constexpr double kReadingStepFactor = 0.85;
// The gyroscope bias the phone's OS leaves (Android's calibrated stream), about the vertical:
// a residual, not a raw MEMS bias (the IPIN 2023 phones' ψ_g drifts by 0.1–0.2°/s).
constexpr double kOsResidualBiasSigmaDegS = 0.2;

}  // namespace

std::string_view to_string(Anchor::Kind k) {
  switch (k) {
    case Anchor::Kind::control_point:
      return "control_point";
    case Anchor::Kind::gnss:
      return "gnss";
    case Anchor::Kind::none:
      return "none";
  }
  return "none";
}

Engine::Impl::Impl(EngineConfig c) : config(std::move(c)) {
  step_model = config.step_model
                   ? *config.step_model
                   : seed_step_model(config.subject.height_m, config.subject.leg_length_m);
  sum.step_model_source = config.step_model ? StepModelSource::subject : StepModelSource::seeded;
  if (!config.step_model && config.device.placement == DevicePlacement::hand) {
    step_model.a_m *= kReadingStepFactor;
    step_model.b_m_per_hz *= kReadingStepFactor;
    sum.step_model_source = StepModelSource::seeded_reading_posture;
  }
  gnss.adaptation.initialise(step_model);
  // With the raw MEMS prior the filter would fit the compass's errors as a bias.
  if (config.gyroscope_bias_removed)
    heading.settings.unknown_bias_sigma_deg_s = kOsResidualBiasSigmaDegS;
  const auto& cal = config.calibration;
  if (cal.gyro_bias_rad_s) {
    const auto& b = *cal.gyro_bias_rad_s;
    gyro_bias.set_stored({b[0], b[1], b[2]});
  }
  if (cal.mag_offset_ut || cal.mag_soft_iron) {
    IronCalibration ic;
    if (cal.mag_offset_ut) ic.offset = *cal.mag_offset_ut;
    if (cal.mag_soft_iron) ic.soft = *cal.mag_soft_iron;
    ic.model = cal.mag_soft_iron ? IronModel::ellipsoid : IronModel::sphere;
    compass.iron = ic;
    compass.stored = true;
  }
  if (cal.declination_deg) {
    compass.declination_rad = *cal.declination_deg * kDeg;
    sum.declination_source = "stored";
  } else if (config.declination_deg) {
    compass.declination_rad = *config.declination_deg * kDeg;
    sum.declination_source = "wmm";
  }
  if (cal.misalignment_deg) {
    misalignment_rad = *cal.misalignment_deg * kDeg;
    sum.misalignment_source = "stored";
  }
  if (config.storey_height_m) altitude.set_storey_height(*config.storey_height_m);
  if (config.grid_azimuth_deg) grid.set_azimuth(*config.grid_azimuth_deg * kDeg);
  compass.cos_offset = std::cos(compass.declination_rad);
  compass.sin_offset = std::sin(compass.declination_rad);
  const DevicePlacement pl = config.device.placement;
  estimate_misalignment_freely =
      !cal.misalignment_deg && pl != DevicePlacement::belt && pl != DevicePlacement::hand;
  // The first known point, whatever its time, is the start of the traverse.
  const ControlPoint* first = nullptr;
  for (const auto& cp : config.control_points)
    if (std::isfinite(cp.t) && (!first || cp.t < first->t)) first = &cp;
  for (const auto& cp : config.control_points)
    if (&cp != first && std::isfinite(cp.t) && std::isfinite(cp.lat) && std::isfinite(cp.lon))
      later_points.push_back(&cp);
  std::sort(later_points.begin(), later_points.end(),
            [](const ControlPoint* x, const ControlPoint* y) { return x->t < y->t; });
  if (first) {
    anchor.kind = Anchor::Kind::control_point;
    anchor.t = first->t;
    anchor.lat = first->lat;
    anchor.lon = first->lon;
    anchor.alt = first->alt;
    anchor.sigma_m = first->sigma_m;
    anchor.name = first->name;
    if (first->floor) altitude.set_start_floor(*first->floor);
  }
}

// ---- per-sample estimators ------------------------------------------------------------------

void Engine::Impl::GyroAzimuth::turn(double d) {
  if ((++turns & 63) == 0) {  // re-synchronised now and then: no drift accumulates
    cos_psi = std::cos(psi);
    sin_psi = std::sin(psi);
    return;
  }
  const double c = 1 - 0.5 * d * d;  // cos and sin of a small angle to second order
  const double c2 = cos_psi * c - sin_psi * d;
  sin_psi = sin_psi * c + cos_psi * d;
  cos_psi = c2;
}

void Engine::Impl::on_accel(double t, Vec3 f) {
  const double dt = t - t_accel;
  t_accel = t;
  still.update_accel(t, f);
  gravity.update_accel(t, f);
  if (steps.walking() && !config.calibration.misalignment_deg && ensure_body()) {
    const Vec3& up = gravity.up;
    const Vec3 lin = f - kGravity * up;
    Vec3 forward = body->x_axis - dot(body->x_axis, up) * up;
    const double nf = norm(forward);
    if (nf > 0.2) {  // the forward axis is not near the vertical
      forward = forward / nf;
      misalignment.add(dot(lin, forward), dot(lin, cross(forward, up)), dt);
    }
  }
  if (body && config.motion_patterns) walking_frame_sample(t, f);
  steps.update(t, f.x, f.y, f.z);
  for (const auto& ev : steps.take_steps()) on_step(ev);
}

void Engine::Impl::on_gyro(double t, Vec3 w) {
  still.update_gyro(t, w);
  gyro_bias.update(t, w, still.still(t));
  const Vec3 wc = w - gyro_bias.bias;
  gravity.update_gyro(t, wc);
  GyroAzimuth& g = gyro_azimuth;
  if (std::isfinite(g.t)) {
    const double dt = t - g.t;
    // The azimuth turns clockwise seen from above: opposite to the rate about the up axis.
    if (dt > 0 && dt < 0.5 && gravity.initialised) {
      const double vertical = dot(wc, gravity.up);
      g.psi -= vertical * dt;
      g.turn(-vertical * dt);
      // Rotation about horizontal axes leaks into ψ_g through the up vector's error; turns
      // about the vertical carry the scale factor's error (seed §4.2: ~1 %).
      const double across = norm(wc - vertical * gravity.up);
      g.tilt_total_rad += across * dt;
      handling.on_gyro(t, wc, gravity.up);
      g.tilt_rate_rad_s += (dt / (0.5 + dt)) * (across - g.tilt_rate_rad_s);
      g.vertical_rotation_rad += std::abs(vertical) * dt;
    }
  }
  g.t = t;
  if (!merge.seen[Sensor::magnetometer]) remember({t, g.psi});
}

bool Engine::Impl::ensure_body() {
  if (body) return true;
  if (!gravity.initialised) return false;
  try {
    body = BodyFrame::from_forward_axis(config.device.forward_axis, gravity.up);
  } catch (const std::invalid_argument&) {
    return false;  // gravity along the forward axis for now: undetermined, try the next sample
  }
  return true;
}

void Engine::Impl::walking_frame_sample(double t, Vec3 f) {
  const bool turned = misalignment_rad != frame.misalignment_rad;
  if (turned) {
    frame.misalignment_rad = misalignment_rad;
    frame.cos_misalignment = std::cos(misalignment_rad);
    frame.sin_misalignment = std::sin(misalignment_rad);
  }
  if ((frame.age++ & 7) == 0 || turned) {
    const auto fwd =
        walking_forward(gravity.up, body->x_axis, frame.cos_misalignment, frame.sin_misalignment);
    frame.valid = fwd.has_value();
    if (frame.valid) {
      frame.up = gravity.up;
      frame.forward = *fwd;
      frame.left = cross(frame.up, frame.forward);
    }
  }
  if (frame.valid)
    motion.add_walking_frame(t, dot(f, frame.forward), dot(f, frame.left), dot(f, frame.up));
}

// ---- per step ---------------------------------------------------------------------------------

// Seed §6: what the accelerometer takes for steps during an elevator ride is not walking.
// A device turned over in the hand (a calibration gesture, a phone taken out of a pocket)
// makes the accelerometer swing like steps; its azimuth and rhythm say nothing of walking,
// and what the heading filter learnt from them (a bias fitted to a waved compass) would
// mislead the walk after: the filter starts again at the first step walked. A limb swinging
// the device at the stride rhythm is walking (handling.hpp).
bool Engine::Impl::walked(const StepEvent& ev) {
  if (altitude.riding_at(ev.t)) {
    ++sum.steps_during_rides;
    return false;
  }
  if (gravity.gyro_seen && handling.handled(ev.t_start, ev.t)) {
    ++sum.steps_while_handled;
    heading.restart();
    return false;
  }
  return true;
}

// The walking direction: the forward axis's azimuth turned by the misalignment.
void Engine::Impl::adopt_misalignment_estimate() {
  if (!config.calibration.misalignment_deg &&
      (misalignment.confident() || (estimate_misalignment_freely && misalignment.estimate_rad()))) {
    misalignment_rad = *misalignment.estimate_rad();
    sum.misalignment_source = "estimated";
  }
}

// Seed §5: the walker's step model and the heading offset as the GNSS has taught them. The
// correction (the offset and its drift since the first baseline) is applied once it is
// significant (three times its σ: it is tested again at every step): a small, uncertain one
// would only add its own noise to an azimuth the compass and gyroscope already hold.
double Engine::Impl::adopt_gnss_learning(double t) {
  const auto learnt = gnss.adaptation.counts();
  if (learnt.length_updates > 0) {
    step_model = gnss.adaptation.step_model();
    sum.step_model_adapted = true;
  }
  const double offset = gnss.adaptation.heading_correction_rad(t);
  return learnt.heading_updates > 0 &&
                 std::abs(offset) > 3 * gnss.adaptation.heading_correction_sigma_rad(t)
             ? offset
             : 0.0;
}

// Seed §2: the pattern of the step tells how the walker moved; the azimuth is where the device
// faces. (The altitude filter's own stairs decision lags a flight's first steps, so its rise is
// not given to the classifier: the acceleration pattern tells stairs at once.) The step's turn
// about the vertical is the gyro azimuth's change over it (ψ_g turns clockwise, the
// classifier's yaw counter-clockwise).
MotionType Engine::Impl::classify_motion(const StepEvent& ev, const StepAltitude& alt) {
  const MotionResult classified =
      config.motion_patterns
          ? motion.classify_turned(ev.t_start, ev.t, -(psi_at(ev.t) - psi_at(ev.t_start)))
          : MotionResult{};
  std::optional<VerticalEvidence> vertical;
  if (altitude.has_barometer())
    vertical = VerticalEvidence{alt.mode == VerticalMode::stairs, alt.rise_m,
                                altitude.barometric_rate(ev.t)};
  return motion_gate.update(classified.type, classified.confidence, classified.rms_mps2, vertical);
}

// What the heading filter said at the step, for post-processing.
void Engine::Impl::save_heading(HeadingRecord& rec, double psi_g, double gnss_offset,
                                double motion_offset) {
  if (gravity.gyro_seen && heading.initialised) {
    rec.valid = true;
    rec.psi_g = psi_g;
    rec.offset = misalignment_rad + gnss_offset + motion_offset;
    heading.save(rec.o, rec.b, rec.c, rec.p);
    if (!rec_predicted) {  // the filter started at this step: nothing was predicted
      heading.save(rec.o_pred, rec.b_pred, rec.c_pred, rec.p_pred);
      rec.starts = true;
    }
  }
  rec_predicted = false;
  records.push_back(rec);
}

void Engine::Impl::count_step(const StepEvent& ev, const HeadingDecision& h) {
  ++sum.steps;
  sum.distance_m = traverse.distance_m;
  if (!std::isfinite(sum.t_first)) sum.t_first = ev.t_start;
  sum.t_last = ev.t;
  sum.disturbed_steps += h.disturbed;
  ++sum.steps_by_source[h.source];
}

void Engine::Impl::on_step(const StepEvent& ev) {
  if (!walked(ev)) return;
  const Window w = window(ev.t_start, ev.t);
  HeadingRecord rec;
  const double psi_g = w.psi_g;
  const bool have_gyro = gravity.gyro_seen;
  const bool have_compass = w.compass_samples > 0;
  const double dt = std::isfinite(last_step_t) ? ev.t - last_step_t : 0;
  last_step_t = ev.t;

  adopt_misalignment_estimate();
  const HeadingDecision heading_at_step = decide_heading(w, dt, rec);
  double azimuth = heading_at_step.azimuth_rad, sigma = heading_at_step.sigma_rad;
  const double raw_azimuth = azimuth + misalignment_rad;
  const double gnss_offset = adopt_gnss_learning(ev.t);
  azimuth = raw_azimuth + gnss_offset;
  rec.gnss_offset = gnss_offset;  // post-processing learns its own from every fix at once
  // Without a compass the filter's σ is that of an azimuth aligned to nothing; once the
  // baselines have given north, the azimuth is as good as they say.
  if (!have_compass && gnss_offset != 0)
    sigma = std::min(sigma, gnss.adaptation.heading_correction_sigma_rad(ev.t));
  const StepLength len = step_length(step_model, ev.frequency_hz);
  resolve_anchor_before(ev.t);
  pass_control_points_before(ev.t);
  // Planimetry: a step on stairs or a slope covers less ground than its length.
  const StepAltitude alt = altitude.on_step(ev.t, len.length_m);
  const MotionType moved = classify_motion(ev, alt);
  const double motion_offset = azimuth_offset_rad(moved);
  const bool displaced = displaces(moved);
  azimuth += motion_offset;
  const double ground_m = displaced ? len.length_m * alt.horizontal_factor : 0.0;
  last_ground_m = ground_m;
  traverse.add({ground_m, displaced ? len.sigma_m : 0.0, azimuth, displaced ? sigma : 0.0});
  gnss.adaptation.on_step({ev.t, ev.frequency_hz, ground_m, raw_azimuth + motion_offset});

  Step s;
  s.index = step_index++;
  s.t = ev.t;
  s.frequency_hz = ev.frequency_hz;
  s.latency_s = std::max(0.0, merge.processed_t - ev.t);
  s.length_m = ground_m;
  s.sigma_length_m = len.sigma_m;
  s.altitude_m = alt.altitude_m;
  s.altitude_datum = alt.datum;
  s.vertical_mode = alt.mode;
  s.motion = moved;
  s.floor = alt.floor;
  for (auto& ride : altitude.take_rides()) sum.elevator_rides.push_back(ride);
  s.azimuth_deg = wrap_2pi(azimuth) / kDeg;
  s.sigma_azimuth_deg = sigma / kDeg;
  s.azimuth_source = heading_at_step.source;
  s.disturbed = heading_at_step.disturbed;
  // w.z is the compass's offset from the gyro azimuth; the compass's own azimuth adds ψ_g.
  if (have_compass) s.compass_azimuth_deg = wrap_2pi(psi_g + w.z + misalignment_rad) / kDeg;
  if (have_gyro && std::isfinite(gyro_azimuth.alignment))
    s.gyro_azimuth_deg = wrap_2pi(psi_g + gyro_azimuth.alignment + misalignment_rad) / kDeg;
  traverse.store(s);
  out.push_back(s);
  save_heading(rec, psi_g, gnss_offset, motion_offset);
  count_step(ev, heading_at_step);
}

// ---- what becomes known after the start -------------------------------------------------------

void Engine::Impl::set_earth_field(double declination_deg, double strength_ut, double dip_deg) {
  config.declination_deg = declination_deg;
  config.field_strength_ut = strength_ut;
  config.field_dip_deg = dip_deg;
  if (config.calibration.declination_deg) return;  // the stored one stays
  compass.declination_rad = declination_deg * kDeg;
  compass.cos_offset = std::cos(compass.declination_rad);
  compass.sin_offset = std::sin(compass.declination_rad);
  sum.declination_source = "wmm";
}

void Engine::Impl::set_grid(double azimuth_deg, int learnt_sessions) {
  config.grid_azimuth_deg = azimuth_deg;
  config.grid_learnt_sessions = learnt_sessions;
  grid.set_azimuth(azimuth_deg * kDeg);
}

// ---- the public face --------------------------------------------------------------------------

Engine::Engine(EngineConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
Engine::~Engine() = default;
Engine::Engine(Engine&&) noexcept = default;
Engine& Engine::operator=(Engine&&) noexcept = default;

void Engine::push_accelerometer(double t, double x, double y, double z) {
  impl_->push_vec3(Sensor::accelerometer, t, {x, y, z});
}
void Engine::push_gyroscope(double t, double x, double y, double z) {
  impl_->push_vec3(Sensor::gyroscope, t, {x, y, z});
}
void Engine::push_magnetometer(double t, double x, double y, double z) {
  impl_->push_vec3(Sensor::magnetometer, t, {x, y, z});
}
void Engine::push_pressure(double t, double hpa) {
  impl_->push_pressure(t, hpa);
}
void Engine::push_gnss(const GnssFix& fix) {
  impl_->push_gnss(fix);
}
void Engine::finish() {
  impl_->finish_all();
}
void Engine::set_earth_field(double declination_deg, double field_strength_ut,
                             double field_dip_deg) {
  impl_->set_earth_field(declination_deg, field_strength_ut, field_dip_deg);
}
void Engine::set_grid(double azimuth_deg, int learnt_sessions) {
  impl_->set_grid(azimuth_deg, learnt_sessions);
}

std::vector<Step> Engine::take_steps(std::vector<HeadingRecord>* records) {
  std::vector<Step> r;
  r.swap(impl_->out);
  if (records) records->insert(records->end(), impl_->records.begin(), impl_->records.end());
  impl_->records.clear();
  return r;
}

std::vector<ScreenedFix> Engine::take_fixes() {
  std::vector<ScreenedFix> r;
  r.swap(impl_->gnss.out);
  return r;
}

EngineSummary Engine::summary() const {
  return impl_->summary();
}

}  // namespace traverse::engine
