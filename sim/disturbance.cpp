#include "sim/disturbance.hpp"

#include <algorithm>

namespace traverse::sim {

Vec3 disturbance_field(const std::vector<Dipole>& sources, const Vec3& at_m) {
  Vec3 b{0, 0, 0};
  for (const Dipole& d : sources) {
    const Vec3 r = at_m - d.position_m;
    const double length = norm(r);
    const double distance = std::max(length, 0.3);
    const Vec3 unit = length > 1e-9 ? (1.0 / length) * r : Vec3{0, 0, 1};
    const double r3 = distance * distance * distance;
    b = b + (1.0 / r3) * (3.0 * dot(d.moment_ut_m3, unit) * unit - d.moment_ut_m3);
  }
  return b;
}

}  // namespace traverse::sim
