// The local tangent plane against east/north/up computed by hand from the closed-form WGS84
// geodetic → Earth-centred conversion and the rotation to the origin's horizon.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <thread>

#include "geo/local_tangent_plane.hpp"

namespace traverse::geo {
namespace {

constexpr double kA = 6378137.0, kF = 1.0 / 298.257223563, kE2 = kF * (2 - kF);
constexpr double kRad = std::numbers::pi / 180.0;

struct Ecef {
  double x, y, z;
};

Ecef ecef(double lat_deg, double lon_deg, double h) {
  const double lat = lat_deg * kRad, lon = lon_deg * kRad;
  const double n = kA / std::sqrt(1 - kE2 * std::sin(lat) * std::sin(lat));
  return {(n + h) * std::cos(lat) * std::cos(lon), (n + h) * std::cos(lat) * std::sin(lon),
          (n * (1 - kE2) + h) * std::sin(lat)};
}

Enu enu_by_hand(const Geodetic& origin, double lat_deg, double lon_deg, double h) {
  const Ecef o = ecef(origin.lat_deg, origin.lon_deg, origin.h_m), p = ecef(lat_deg, lon_deg, h);
  const double dx = p.x - o.x, dy = p.y - o.y, dz = p.z - o.z;
  const double sl = std::sin(origin.lat_deg * kRad), cl = std::cos(origin.lat_deg * kRad);
  const double so = std::sin(origin.lon_deg * kRad), co = std::cos(origin.lon_deg * kRad);
  return {-so * dx + co * dy, -sl * co * dx - sl * so * dy + cl * dz,
          cl * co * dx + cl * so * dy + sl * dz};
}

const Geodetic kLausanne{46.5191, 6.5668, 400.0};

TEST(LocalTangentPlane, OriginIsZero) {
  const LocalTangentPlane plane(kLausanne.lat_deg, kLausanne.lon_deg, kLausanne.h_m);
  const Enu o = plane.to_local(kLausanne.lat_deg, kLausanne.lon_deg, kLausanne.h_m);
  EXPECT_NEAR(o.e_m, 0, 1e-9);
  EXPECT_NEAR(o.n_m, 0, 1e-9);
  EXPECT_NEAR(o.u_m, 0, 1e-9);
  EXPECT_DOUBLE_EQ(plane.origin().lat_deg, kLausanne.lat_deg);
}

// A point on the origin's parallel, 100 m of arc to the east: e ≈ 100 m, and the parallel (a
// circle of radius p about the axis) falls d²/2p away from the tangent towards the axis, which
// is d²/2p · sin φ north and d²/2p · cos φ down: under a millimetre each.
TEST(LocalTangentPlane, PointOnTheParallelHundredMetresEast) {
  const LocalTangentPlane plane(kLausanne.lat_deg, kLausanne.lon_deg, kLausanne.h_m);
  const double n = kA / std::sqrt(1 - kE2 * std::pow(std::sin(kLausanne.lat_deg * kRad), 2));
  const double parallel_radius = (n + kLausanne.h_m) * std::cos(kLausanne.lat_deg * kRad);
  const double dlon_deg = 100.0 / parallel_radius / kRad;
  const Enu got = plane.to_local(kLausanne.lat_deg, kLausanne.lon_deg + dlon_deg, kLausanne.h_m);
  const Enu want =
      enu_by_hand(kLausanne, kLausanne.lat_deg, kLausanne.lon_deg + dlon_deg, kLausanne.h_m);
  EXPECT_NEAR(got.e_m, 100.0, 1e-3);
  const double sag = 100.0 * 100.0 / (2 * parallel_radius);
  EXPECT_NEAR(got.n_m, sag * std::sin(kLausanne.lat_deg * kRad), 1e-6);
  EXPECT_NEAR(got.u_m, -sag * std::cos(kLausanne.lat_deg * kRad), 1e-6);
  EXPECT_NEAR(got.e_m, want.e_m, 1e-6);
  EXPECT_NEAR(got.n_m, want.n_m, 1e-6);
  EXPECT_NEAR(got.u_m, want.u_m, 1e-6);
}

TEST(LocalTangentPlane, AgreesWithHandComputationKilometresAway) {
  const LocalTangentPlane plane(kLausanne.lat_deg, kLausanne.lon_deg, kLausanne.h_m);
  for (const Geodetic& p : {Geodetic{46.6, 6.4, 800}, Geodetic{46.4, 6.7, 350},
                            Geodetic{47.5, 8.5, 0}, Geodetic{46.5191, 6.5668, 1400}}) {
    const Enu got = plane.to_local(p.lat_deg, p.lon_deg, p.h_m);
    const Enu want = enu_by_hand(kLausanne, p.lat_deg, p.lon_deg, p.h_m);
    EXPECT_NEAR(got.e_m, want.e_m, 1e-6) << p.lat_deg << " " << p.lon_deg;
    EXPECT_NEAR(got.n_m, want.n_m, 1e-6) << p.lat_deg << " " << p.lon_deg;
    EXPECT_NEAR(got.u_m, want.u_m, 1e-6) << p.lat_deg << " " << p.lon_deg;
  }
}

TEST(LocalTangentPlane, RoundTripsToANanodegree) {
  for (const Geodetic& origin :
       {kLausanne, Geodetic{49.4521, 11.0767, 310}, Geodetic{-33.86, 151.2, 5},
        Geodetic{89.9, -120, 0}, Geodetic{0, 179.99, -20}}) {
    const LocalTangentPlane plane(origin.lat_deg, origin.lon_deg, origin.h_m);
    for (double e = -5000; e <= 5000; e += 2500) {
      for (double n = -5000; n <= 5000; n += 2500) {
        const double u = 0.01 * (e - n);
        const Geodetic g = plane.to_geodetic(e, n, u);
        const Enu back = plane.to_local(g.lat_deg, g.lon_deg, g.h_m);
        EXPECT_NEAR(back.e_m, e, 1e-6);
        EXPECT_NEAR(back.n_m, n, 1e-6);
        EXPECT_NEAR(back.u_m, u, 1e-6);
        const Enu local = plane.to_local(g.lat_deg, g.lon_deg, g.h_m);
        const Geodetic again = plane.to_geodetic(local.e_m, local.n_m, local.u_m);
        EXPECT_NEAR(again.lat_deg, g.lat_deg, 1e-9);
        EXPECT_NEAR(std::remainder(again.lon_deg - g.lon_deg, 360.0), 0, 1e-9);
        EXPECT_NEAR(again.h_m, g.h_m, 1e-6);
      }
    }
  }
}

TEST(LocalTangentPlane, MovesAndWorksInParallelThreads) {
  LocalTangentPlane a(kLausanne.lat_deg, kLausanne.lon_deg, kLausanne.h_m);
  LocalTangentPlane b(std::move(a));
  LocalTangentPlane c(0, 0, 0);
  c = std::move(b);
  EXPECT_NEAR(c.to_local(kLausanne.lat_deg, kLausanne.lon_deg, kLausanne.h_m).e_m, 0, 1e-9);

  const auto walk = [](double lat0, double lon0, double* worst) {
    const LocalTangentPlane plane(lat0, lon0, 0);
    for (int i = 0; i < 2000; ++i) {
      const Geodetic g = plane.to_geodetic(i, -i, 0);
      const Enu back = plane.to_local(g.lat_deg, g.lon_deg, g.h_m);
      *worst = std::max(*worst, std::abs(back.e_m - i));
    }
  };
  double worst1 = 0, worst2 = 0;
  std::thread t1(walk, 46.5, 6.5, &worst1), t2(walk, -20.0, 30.0, &worst2);
  t1.join();
  t2.join();
  EXPECT_LT(worst1, 1e-6);
  EXPECT_LT(worst2, 1e-6);
}

TEST(LocalTangentPlane, RejectsBadInputNamingIt) {
  try {
    LocalTangentPlane bad(95, 0, 0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("latitude"), std::string::npos) << e.what();
  }
  const LocalTangentPlane plane(kLausanne.lat_deg, kLausanne.lon_deg, kLausanne.h_m);
  try {
    plane.to_geodetic(0, NAN, 0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("north"), std::string::npos) << e.what();
  }
  EXPECT_THROW(plane.to_local(-91, 0, 0), std::invalid_argument);
  EXPECT_THROW(plane.to_local(0, INFINITY, 0), std::invalid_argument);
}

}  // namespace
}  // namespace traverse::geo
