#include "sim/simulator.hpp"

#include <cmath>
#include <stdexcept>

#include "sim/motion.hpp"
#include "sim/random.hpp"
#include "sim/sample_clock.hpp"
#include "sim/scenarios.hpp"
#include "sim/sensors.hpp"
#include "sim/walk_plan.hpp"

namespace traverse::sim {

namespace {

// Independent random streams, one per purpose.
enum Stream : std::uint64_t {
  kWalk = 1,
  kBody,
  kDevice,
  kClocks,
  kAccelerometer,
  kGyroscope,
  kMagnetometer,
  kBarometer,
  kGnss
};

double wrap_degrees(double radians) {
  const double d = std::fmod(radians / kDegree, 360.0);
  return d < 0 ? d + 360.0 : d;
}

// Leg length and the step model from stature (Ladetto: step length scales with height): for
// 1.78 m, L = 0.24 + 0.28 f, 0.74 m at 1.8 Hz.
StepModel step_model_for(double height_m) {
  StepModel m;
  m.a_m = 0.135 * height_m;
  m.b_m_per_hz = 0.157 * height_m;
  return m;
}

Mat3 inverse(const Mat3& a) {
  const double c00 = a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1);
  const double c01 = a(1, 2) * a(2, 0) - a(1, 0) * a(2, 2);
  const double c02 = a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0);
  const double det = a(0, 0) * c00 + a(0, 1) * c01 + a(0, 2) * c02;
  Mat3 inv;
  inv(0, 0) = c00 / det;
  inv(1, 0) = c01 / det;
  inv(2, 0) = c02 / det;
  inv(0, 1) = (a(0, 2) * a(2, 1) - a(0, 1) * a(2, 2)) / det;
  inv(1, 1) = (a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0)) / det;
  inv(2, 1) = (a(0, 1) * a(2, 0) - a(0, 0) * a(2, 1)) / det;
  inv(0, 2) = (a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1)) / det;
  inv(1, 2) = (a(0, 2) * a(1, 0) - a(0, 0) * a(1, 2)) / det;
  inv(2, 2) = (a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0)) / det;
  return inv;
}

// The planned steps as the truth reports them: where each ends, its length and azimuth.
std::vector<TruthStep> truth_steps(const WalkPlan& plan) {
  std::vector<TruthStep> steps;
  for (const PlannedStep& p : plan.steps)
    steps.push_back({p.t_end, p.e1_m, p.n1_m, p.length_m, wrap_degrees(p.azimuth_rad),
                     p.frequency_hz, p.motion});
  return steps;
}

// The walked path at 10 Hz, from 0 to `end` s.
std::vector<TruthSample> truth_path(const Motion& motion, double end) {
  const auto samples = static_cast<std::size_t>(std::floor(end * 10 + 1e-9)) + 1;
  std::vector<TruthSample> path;
  path.reserve(samples);
  for (std::size_t k = 0; k < samples; ++k) {
    const double at = 0.1 * static_cast<double>(k);
    const Vec3 p = motion.position(at);
    path.push_back({at, p[0], p[1], p[2], wrap_degrees(motion.heading(at))});
  }
  return path;
}

}  // namespace

std::vector<ScenarioName> scenarios() {
  std::vector<ScenarioName> v;
  for (const ScenarioInfo& s : scenario_catalogue()) v.push_back({s.name, s.description});
  return v;
}

std::vector<std::string> scenario_names() {
  std::vector<std::string> v;
  for (const ScenarioInfo& s : scenario_catalogue()) v.push_back(s.name);
  return v;
}

Simulation simulate(std::string_view scenario, const ScenarioOptions& options) {
  const Script script = scenario_script(scenario);
  Placement placement = placement_named(options.placement);
  if (!(options.height_m > 0.5 && options.height_m < 2.5))
    throw std::invalid_argument("height_m: expected a stature between 0.5 and 2.5 m, found " +
                                std::to_string(options.height_m));
  const std::uint64_t seed = options.seed;
  const StepModel model = step_model_for(options.height_m);
  const LocalFrame frame{options.lat0, options.lon0, options.h0};
  const double gravity = normal_gravity(options.lat0, options.h0);

  Random walk_random(seed, kWalk), body_random(seed, kBody), device_random(seed, kDevice);
  Motion motion(plan_walk(script, model, walk_random), placement, script.handling, script.hill_m,
                options.misalignment_deg, gravity, body_random);
  const SensorErrors errors = SensorErrors::draw(device_random);
  const double end = motion.duration();

  // Every stream on its own clock, starting a little apart as on a real device.
  Random clocks(seed, kClocks);
  const SampleClock accelerometer_clock{100, clocks.uniform(0.0, 0.01), 0.0004, 0.001};
  const SampleClock gyroscope_clock{100, clocks.uniform(0.002, 0.03), 0.0004, 0.001};
  const SampleClock magnetometer_clock{50, clocks.uniform(0.02, 0.2), 0.0008, 0.002};
  const SampleClock barometer_clock{5, clocks.uniform(0.1, 0.6), 0.005, 0.0};
  const double first_fix = clocks.uniform(2.0, 4.0);

  Simulation sim;
  engine::Session& s = sim.session;
  s.format = "traverse-session/1";
  s.id = "sim-" + script.name + "-" + std::to_string(seed);
  s.t0_unix = options.t0_unix;
  s.device = {
      "sim-" + placement.name, "traverse-sim",
      engine::placement_from_string(placement.name).value_or(engine::DevicePlacement::unknown),
      placement.forward_axis};
  s.subject = {"sim-walker", options.height_m, 0.53 * options.height_m};

  Random accelerometer(seed, kAccelerometer), gyroscope(seed, kGyroscope),
      magnetometer(seed, kMagnetometer), barometer(seed, kBarometer), gnss(seed, kGnss);
  s.accelerometer = synthesise_accelerometer(
      motion, accelerometer_clock.instants(end, accelerometer), errors, accelerometer);
  s.gyroscope =
      synthesise_gyroscope(motion, gyroscope_clock.instants(end, gyroscope), errors, gyroscope);
  MagnetometerRecord mag =
      synthesise_magnetometer(motion, magnetometer_clock.instants(end, magnetometer), errors,
                              options.field, script.disturbances, magnetometer);
  s.magnetometer = std::move(mag.series);
  s.barometer = synthesise_barometer(motion, barometer_clock.instants(end, barometer), options.h0,
                                     errors, barometer);
  GnssRecord fixes = synthesise_gnss(motion, script, frame, first_fix, gnss);
  s.gnss = std::move(fixes.series);

  for (const Arrival& a : motion.plan().arrivals) {
    if (!a.control_point) continue;
    const double ground = motion.position(a.t)[2];
    const auto g = frame.to_geodetic(a.e_m, a.n_m, ground);
    engine::ControlPoint cp;
    cp.t = a.t;
    cp.lat = g[0];
    cp.lon = g[1];
    cp.alt = g[2];
    cp.sigma_m = 0.2;
    cp.floor = 0;
    cp.name = a.name;
    s.control_points.push_back(cp);
  }
  if (options.store_calibration) {
    s.calibration.mag_offset_ut = errors.hard_iron_ut;
    s.calibration.mag_soft_iron = inverse(errors.soft_iron).m;  // applied after the offset
    s.calibration.gyro_bias_rad_s = errors.gyroscope_bias_rad_s;
  }

  sim.truth = {.scenario = script.name,
               .lat0 = options.lat0,
               .lon0 = options.lon0,
               .h0 = options.h0,
               .t0_unix = options.t0_unix,
               .field = options.field,
               .steps = truth_steps(motion.plan()),
               .path = truth_path(motion, end),
               .disturbed = std::move(mag.disturbed),
               .gnss_outages = std::move(fixes.outages),
               .still = motion.plan().still,
               .gyro_bias_rad_s = errors.gyroscope_bias_rad_s,
               .accel_bias_m_s2 = errors.accelerometer_bias_m_s2,
               .hard_iron_ut = errors.hard_iron_ut,
               .soft_iron = errors.soft_iron.m,
               .step_a = model.a_m,
               .step_b = model.b_m_per_hz,
               .step_sigma_m = model.sigma_ref_m,
               .height_m = options.height_m,
               .placement = placement.name,
               .forward_axis = placement.forward_axis,
               .misalignment_deg = options.misalignment_deg,
               .device_height_m = placement.device_height_m,
               .gravity_m_s2 = gravity,
               .duration_s = end,
               .distance_m = motion.plan().distance_m};
  return sim;
}

}  // namespace traverse::sim
