#pragma once
// Local magnetic disturbances (parked cars, tram rails, steel structures) as magnetic dipoles:
// B = k (3 (m̂·r̂) r̂ − m̂) / r³, so they fade as 1/r³ and are negligible beyond 5–15 m.
#include <vector>

#include "sim/rotation.hpp"

namespace traverse::sim {

struct Dipole {
  Vec3 position_m{};    // east, north, up (above the ground at the start)
  Vec3 moment_ut_m3{};  // μ0 m / 4π: the field along the axis at 1 m is twice this, µT
};

// The disturbance field at a point, east/north/up µT. Closer than 0.3 m the field is held at its
// 0.3 m value: nobody walks through a car.
Vec3 disturbance_field(const std::vector<Dipole>& sources, const Vec3& at_m);

}  // namespace traverse::sim
