#pragma once
// The local east/north/up plane of a traverse: Cartesian, tangent to the WGS84 ellipsoid at the
// origin, up along the ellipsoid normal. The engine walks steps in it (paper Eq. 5–6 sum step
// vectors on a plane); this converts exactly, through Earth-centred coordinates, to and from
// WGS84, so that a walk of kilometres keeps no flat-earth error.
#include <memory>

namespace traverse::geo {

struct Geodetic {
  double lat_deg = 0, lon_deg = 0;  // WGS84
  double h_m = 0;                   // height above the ellipsoid
};

struct Enu {
  double e_m = 0, n_m = 0, u_m = 0;
};

class LocalTangentPlane {
 public:
  // Throws std::invalid_argument for a latitude outside [-90, 90] or a non-finite value.
  LocalTangentPlane(double lat0_deg, double lon0_deg, double h0_m);
  ~LocalTangentPlane();
  LocalTangentPlane(LocalTangentPlane&&) noexcept;
  LocalTangentPlane& operator=(LocalTangentPlane&&) noexcept;
  LocalTangentPlane(const LocalTangentPlane&) = delete;
  LocalTangentPlane& operator=(const LocalTangentPlane&) = delete;

  const Geodetic& origin() const;

  // Both throw std::invalid_argument for non-finite input or a latitude outside [-90, 90].
  // One object must not be used by two threads at once; distinct objects may.
  Geodetic to_geodetic(double e, double n, double u) const;
  Enu to_local(double lat_deg, double lon_deg, double h_m) const;

 private:
  struct Pipeline;
  std::unique_ptr<Pipeline> pipeline_;
};

}  // namespace traverse::geo
