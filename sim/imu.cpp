#include "sim/sensors.hpp"

namespace traverse::sim {

namespace {
template <class Truth>
engine::Vec3Series sample(const std::vector<double>& t, const Vec3& bias, double noise,
                          Random& random, Truth truth) {
  engine::Vec3Series s;
  s.t = t;
  s.x.reserve(t.size());
  s.y.reserve(t.size());
  s.z.reserve(t.size());
  for (const double at : t) {
    const Vec3 v = truth(at);
    s.x.push_back(v[0] + bias[0] + random.normal(0, noise));
    s.y.push_back(v[1] + bias[1] + random.normal(0, noise));
    s.z.push_back(v[2] + bias[2] + random.normal(0, noise));
  }
  return s;
}
}  // namespace

engine::Vec3Series synthesise_accelerometer(const Motion& motion, const std::vector<double>& t,
                                            const SensorErrors& errors, Random& random) {
  return sample(t, errors.accelerometer_bias_m_s2, errors.accelerometer_noise_m_s2, random,
                [&](double at) { return motion.specific_force(at); });
}

engine::Vec3Series synthesise_gyroscope(const Motion& motion, const std::vector<double>& t,
                                        const SensorErrors& errors, Random& random) {
  return sample(t, errors.gyroscope_bias_rad_s, errors.gyroscope_noise_rad_s, random,
                [&](double at) { return motion.angular_velocity(at); });
}

}  // namespace traverse::sim
