#include <cmath>

#include "sim/sensors.hpp"

namespace traverse::sim {

SensorErrors SensorErrors::draw(Random& random) {
  SensorErrors e;
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    e.accelerometer_bias_m_s2[k] = random.uniform(-0.03, 0.03);
    // MEMS gyroscopes of phones and belt units: 0.5–1 °/s per axis, either sign.
    e.gyroscope_bias_rad_s[k] = random.sign() * random.uniform(0.5, 1.0) * kDegree;
    e.hard_iron_ut[k] = random.uniform(-25, 25);
  }
  // Soft iron: symmetric, within a few per cent of the identity.
  for (int r = 0; r < 3; ++r) e.soft_iron(r, r) = 1 + random.uniform(-0.06, 0.06);
  for (int r = 0; r < 3; ++r)
    for (int c = r + 1; c < 3; ++c)
      e.soft_iron(r, c) = e.soft_iron(c, r) = random.uniform(-0.03, 0.03);
  return e;
}

}  // namespace traverse::sim
