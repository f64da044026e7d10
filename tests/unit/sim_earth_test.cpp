#include <gtest/gtest.h>

#include <cmath>

#include "sim/disturbance.hpp"
#include "sim/earth.hpp"
#include "sim/rotation.hpp"

namespace traverse::sim {
namespace {

TEST(SimEarth, DefaultFieldIsLausanne2026) {
  const EarthField f = default_field();
  const double horizontal = std::hypot(f.north_nt, f.east_nt);
  EXPECT_NEAR(std::atan2(f.east_nt, f.north_nt) / kDegree, 2.9, 1e-9);
  EXPECT_NEAR(std::atan2(f.down_nt, horizontal) / kDegree, 63.5, 1e-9);
  EXPECT_NEAR(std::hypot(horizontal, f.down_nt), 47500, 1e-6);
  EXPECT_NEAR(horizontal, 21194.4, 0.1);  // 47500 cos 63.5° = 47500 × 0.446198
}

TEST(SimEarth, FieldFromAnglesAxes) {
  const EarthField north = field_from_angles(0, 0, 1000);
  EXPECT_NEAR(north.north_nt, 1000, 1e-9);
  EXPECT_NEAR(north.east_nt, 0, 1e-9);
  EXPECT_NEAR(north.down_nt, 0, 1e-9);
  const EarthField east_down = field_from_angles(90, 30, 1000);
  EXPECT_NEAR(east_down.north_nt, 0, 1e-9);
  EXPECT_NEAR(east_down.east_nt, 866.0254, 1e-4);
  EXPECT_NEAR(east_down.down_nt, 500, 1e-9);
}

TEST(SimEarth, StandardAtmosphere) {
  EXPECT_DOUBLE_EQ(isa_pressure_hpa(0), 1013.25);
  EXPECT_NEAR(isa_pressure_hpa(1000), 898.746, 0.001);  // ICAO table: 898.76
  // About 0.12 hPa per metre near sea level.
  EXPECT_NEAR(isa_pressure_hpa(0) - isa_pressure_hpa(1), 0.1201, 0.0005);
}

TEST(SimEarth, NormalGravity) {
  EXPECT_NEAR(normal_gravity(0, 0), 9.7803253359, 1e-10);
  EXPECT_NEAR(normal_gravity(90, 0), 9.8321849378, 1e-9);
  EXPECT_NEAR(normal_gravity(46.5, 500), 9.8060120, 1e-6);
}

TEST(SimEarth, TangentPlaneToGeodetic) {
  const LocalFrame frame{46.5197, 6.6323, 500};
  const auto origin = frame.to_geodetic(0, 0, 0);
  EXPECT_NEAR(origin[0], 46.5197, 1e-11);
  EXPECT_NEAR(origin[1], 6.6323, 1e-11);
  EXPECT_NEAR(origin[2], 500, 1e-12);
  // Reference: ENU → ECEF → geodetic with Heikkinen's closed form, computed separately.
  const auto north = frame.to_geodetic(0, 1000, 0);
  EXPECT_NEAR(north[0], 46.5286952096, 2e-9);
  EXPECT_NEAR(north[1], 6.6323, 2e-9);
  const auto east = frame.to_geodetic(1000, 0, 12);
  EXPECT_NEAR(east[0], 46.5196992578, 2e-9);  // the plane leaves the parallel: −8 cm
  EXPECT_NEAR(east[1], 6.6453308660, 2e-9);
  EXPECT_DOUBLE_EQ(east[2], 512);
  const auto south_west = frame.to_geodetic(-700, -1200, 0);
  EXPECT_NEAR(south_west[0], 46.5089053662, 2e-9);
  EXPECT_NEAR(south_west[1], 6.6231801997, 2e-9);
}

TEST(SimDisturbance, DipoleFieldFadesAsInverseCube) {
  const std::vector<Dipole> car{{{0, 0, 0}, {0, 0, 100}}};  // 100 µT·m³, axis up
  // On the axis: 2k/r³; in the equatorial plane: −k/r³.
  EXPECT_NEAR(disturbance_field(car, {0, 0, 2})[2], 2 * 100 / 8.0, 1e-12);
  EXPECT_NEAR(disturbance_field(car, {3, 0, 0})[2], -100 / 27.0, 1e-12);
  EXPECT_NEAR(disturbance_field(car, {3, 0, 0})[0], 0, 1e-12);
  const double at5 = norm(disturbance_field(car, {0, 5, 0}));
  const double at10 = norm(disturbance_field(car, {0, 10, 0}));
  EXPECT_NEAR(at5 / at10, 8.0, 1e-9);
  // Never infinite, even at the source.
  EXPECT_TRUE(std::isfinite(norm(disturbance_field(car, {0, 0, 0}))));
}

}  // namespace
}  // namespace traverse::sim
