#pragma once
// The sensors, each sampling the motion on its own clock with its own errors.
#include <utility>
#include <vector>

#include "engine/session.hpp"
#include "sim/disturbance.hpp"
#include "sim/earth.hpp"
#include "sim/motion.hpp"
#include "sim/sample_clock.hpp"
#include "sim/script.hpp"

namespace traverse::sim {

using Intervals = std::vector<std::pair<double, double>>;

struct SensorErrors {
  Vec3 accelerometer_bias_m_s2{};
  double accelerometer_noise_m_s2 = 0.05;
  Vec3 gyroscope_bias_rad_s{};
  double gyroscope_noise_rad_s = 0.003;
  Vec3 hard_iron_ut{};
  Mat3 soft_iron;  // measured = soft_iron · field + hard_iron
  double magnetometer_noise_ut = 0.3;
  double barometer_noise_hpa = 0.02;

  static SensorErrors draw(Random& random);  // biases and iron of one plausible device
};

// Specific force (gait acceleration − gravity, in the device frame) plus bias and white noise.
engine::Vec3Series synthesise_accelerometer(const Motion& motion, const std::vector<double>& t,
                                            const SensorErrors& errors, Random& random);

// The device frame's true angular velocity plus a constant bias and white noise.
engine::Vec3Series synthesise_gyroscope(const Motion& motion, const std::vector<double>& t,
                                        const SensorErrors& errors, Random& random);

struct MagnetometerRecord {
  engine::Vec3Series series;
  Intervals disturbed;  // where the local disturbance exceeds kDisturbedUt
};
inline constexpr double kDisturbedUt = 1.0;  // ~3° of azimuth with a 21 µT horizontal field

// soft_iron · (R_deviceᵀ · (B_earth + disturbance)) + hard_iron + noise.
MagnetometerRecord synthesise_magnetometer(const Motion& motion, const std::vector<double>& t,
                                           const SensorErrors& errors, const EarthField& field,
                                           const std::vector<Dipole>& disturbances, Random& random);

// ISA pressure at the device's height (h0 + ground + device height) plus noise.
engine::PressureSeries synthesise_barometer(const Motion& motion, const std::vector<double>& t,
                                            double h0_m, const SensorErrors& errors,
                                            Random& random);

struct GnssRecord {
  engine::GnssSeries series;
  Intervals outages;  // epochs without a fix after the first one
};

// 1 Hz fixes with time-correlated errors whose size matches the reported h_acc (3–8 m).
GnssRecord synthesise_gnss(const Motion& motion, const Script& script, const LocalFrame& frame,
                           double first_fix_s, Random& random);

}  // namespace traverse::sim
