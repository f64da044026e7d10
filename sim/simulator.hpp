#pragma once
// The simulator: a known walk and the sensor session it would have produced, for end-to-end
// tests with known truth. Everything is deterministic from the seed.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/motion_type.hpp"
#include "engine/session.hpp"
#include "sim/earth.hpp"

namespace traverse::sim {

struct TruthStep {  // one step, at its foot strike
  double t;         // end of the step, seconds since t0
  double e_m, n_m;  // where it ends, local tangent plane at the start
  double length_m;
  double azimuth_deg;  // direction of the step's displacement, clockwise from true north, [0, 360)
  double frequency_hz;
  engine::MotionType motion =
      engine::MotionType::forward;  // how the step was made (turning: no displacement)
};

struct TruthSample {  // 10 Hz
  double t;
  double e_m, n_m, u_m;  // the walker on the ground; u_m is the ground height above h0
  double heading_deg;    // walking direction of the body, [0, 360) (the pelvis swings about it)
};

using Intervals = std::vector<std::pair<double, double>>;

struct Truth {
  std::string scenario;
  double lat0 = 0, lon0 = 0, h0 = 0;  // the start: origin of e/n, ground height h0 (ellipsoidal)
  double t0_unix = 0;
  EarthField field;
  std::vector<TruthStep> steps;
  std::vector<TruthSample> path;
  Intervals disturbed;     // where a local disturbance exceeds 1 µT at the device
  Intervals gnss_outages;  // runs of missing 1 Hz epochs after the first fix
  Intervals still;         // standing and the device untouched (body sway only)
  std::array<double, 3> gyro_bias_rad_s{};
  std::array<double, 3> accel_bias_m_s2{};
  std::array<double, 3> hard_iron_ut{};
  std::array<double, 9> soft_iron{};  // row-major: measured = soft_iron · field + hard_iron
  double step_a = 0, step_b = 0;      // the walker's step model: length = a + b · frequency (m)
  double step_sigma_m = 0;            // natural step variation at 1.8 Hz (σ² ∝ 1/f)
  double height_m = 0;
  std::string placement, forward_axis;
  double misalignment_deg = 0;  // device forward axis clockwise of the walking direction
  double device_height_m = 0;   // above the ground
  double gravity_m_s2 = 0;
  double duration_s = 0, distance_m = 0;
};

struct Simulation {
  engine::Session session;
  Truth truth;
};

struct ScenarioOptions {
  std::uint64_t seed = 1;
  EarthField field = default_field();  // fill from geo::wmm_field for another site or date
  std::string placement = "belt";      // placement_names() (sim/motion.hpp)
  double lat0 = 46.5197, lon0 = 6.6323, h0 = 500;  // Lausanne
  double t0_unix = 1780304400;                     // 2026-06-01T09:00:00Z
  double height_m = 1.78;
  double misalignment_deg = 0;
  bool store_calibration = false;  // put the true biases and iron into Session::calibration
};

struct ScenarioName {
  std::string name, description;
};
std::vector<ScenarioName> scenarios();  // with one-line descriptions
std::vector<std::string> scenario_names();

// std::invalid_argument for an unknown scenario (listing the names) or placement.
Simulation simulate(std::string_view scenario, const ScenarioOptions& options = {});

// The truth as JSON, written by hand; doubles round-trip exactly (shortest form), NaN is null.
std::string truth_to_json(const Truth& truth);

}  // namespace traverse::sim
