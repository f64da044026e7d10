#include "sim/sensors.hpp"

namespace traverse::sim {

MagnetometerRecord synthesise_magnetometer(const Motion& motion, const std::vector<double>& t,
                                           const SensorErrors& errors, const EarthField& field,
                                           const std::vector<Dipole>& disturbances,
                                           Random& random) {
  MagnetometerRecord r;
  engine::Vec3Series& s = r.series;
  s.t = t;
  s.x.reserve(t.size());
  s.y.reserve(t.size());
  s.z.reserve(t.size());
  const Vec3 earth{field.east_nt * 1e-3, field.north_nt * 1e-3, -field.down_nt * 1e-3};  // ENU µT
  double last_disturbed = -1e300;
  for (const double at : t) {
    const Vec3 disturbance = disturbance_field(disturbances, motion.device_position(at));
    const Vec3 in_device = transpose(motion.attitude(at)) * (earth + disturbance);
    const Vec3 m = errors.soft_iron * in_device + errors.hard_iron_ut;
    s.x.push_back(m[0] + random.normal(0, errors.magnetometer_noise_ut));
    s.y.push_back(m[1] + random.normal(0, errors.magnetometer_noise_ut));
    s.z.push_back(m[2] + random.normal(0, errors.magnetometer_noise_ut));
    if (norm(disturbance) > kDisturbedUt) {
      if (at - last_disturbed <= 0.1)
        r.disturbed.back().second = at;
      else
        r.disturbed.emplace_back(at, at);
      last_disturbed = at;
    }
  }
  return r;
}

}  // namespace traverse::sim
