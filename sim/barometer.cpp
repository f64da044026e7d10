#include "sim/sensors.hpp"

namespace traverse::sim {

engine::PressureSeries synthesise_barometer(const Motion& motion, const std::vector<double>& t,
                                            double h0_m, const SensorErrors& errors,
                                            Random& random) {
  engine::PressureSeries s;
  s.t = t;
  s.pressure_hpa.reserve(t.size());
  // The simulator has no geoid: the standard atmosphere is applied to the ellipsoidal height.
  for (const double at : t)
    s.pressure_hpa.push_back(isa_pressure_hpa(h0_m + motion.device_position(at)[2]) +
                             random.normal(0, errors.barometer_noise_hpa));
  return s;
}

}  // namespace traverse::sim
