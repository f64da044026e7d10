// WGS84 (lon, lat, h) → Earth-centred Cartesian (proj=cart) → east/north/up about the origin
// (proj=topocentric): a rotation and a translation, both exact, as is the inverse.
#include "geo/local_tangent_plane.hpp"

#include <proj.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "geo/proj_context.hpp"

namespace traverse::geo {
namespace {

void require_latitude(const char* who, double lat_deg) {
  if (lat_deg >= -90.0 && lat_deg <= 90.0) return;
  std::ostringstream message;
  message << who << ": latitude must be in [-90, 90] degrees, got " << lat_deg;
  throw std::invalid_argument(message.str());
}

void require_finite(const char* who, const char* what, double value) {
  if (std::isfinite(value)) return;
  std::ostringstream message;
  message << who << ": " << what << " must be finite, got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

struct LocalTangentPlane::Pipeline {
  Geodetic origin;
  detail::ProjContext context;  // declared before the PJ, so destroyed after it
  detail::Pj pj;
};

LocalTangentPlane::LocalTangentPlane(double lat0_deg, double lon0_deg, double h0_m) {
  constexpr const char* who = "LocalTangentPlane";
  require_latitude(who, lat0_deg);
  require_finite(who, "origin longitude", lon0_deg);
  require_finite(who, "origin height", h0_m);

  pipeline_ = std::make_unique<Pipeline>();
  pipeline_->origin = {lat0_deg, lon0_deg, h0_m};
  std::ostringstream definition;
  definition.precision(17);
  definition << "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad"
             << " +step +proj=cart +ellps=WGS84"
             << " +step +proj=topocentric +ellps=WGS84 +lat_0=" << lat0_deg
             << " +lon_0=" << lon0_deg << " +h_0=" << h0_m;
  pipeline_->pj.reset(proj_create(pipeline_->context.get(), definition.str().c_str()));
  if (!pipeline_->pj) {
    throw std::runtime_error(std::string(who) + ": PROJ refused the pipeline \"" +
                             definition.str() + "\": " + pipeline_->context.error());
  }
}

LocalTangentPlane::~LocalTangentPlane() = default;
LocalTangentPlane::LocalTangentPlane(LocalTangentPlane&&) noexcept = default;
LocalTangentPlane& LocalTangentPlane::operator=(LocalTangentPlane&&) noexcept = default;

const Geodetic& LocalTangentPlane::origin() const {
  return pipeline_->origin;
}

Geodetic LocalTangentPlane::to_geodetic(double e, double n, double u) const {
  constexpr const char* who = "LocalTangentPlane::to_geodetic";
  require_finite(who, "east", e);
  require_finite(who, "north", n);
  require_finite(who, "up", u);
  PJ* pj = pipeline_->pj.get();
  proj_errno_reset(pj);
  pipeline_->context.clear();
  const PJ_COORD c = proj_trans(pj, PJ_INV, proj_coord(e, n, u, 0));
  if (!std::isfinite(c.xyz.x) || c.xyz.x == HUGE_VAL) {
    std::ostringstream message;
    message << who << ": PROJ failed for e=" << e << " n=" << n << " u=" << u << ": "
            << pipeline_->context.error(pj);
    throw std::invalid_argument(message.str());
  }
  return {c.lpz.phi, c.lpz.lam, c.lpz.z};
}

Enu LocalTangentPlane::to_local(double lat_deg, double lon_deg, double h_m) const {
  constexpr const char* who = "LocalTangentPlane::to_local";
  require_latitude(who, lat_deg);
  require_finite(who, "longitude", lon_deg);
  require_finite(who, "height", h_m);
  PJ* pj = pipeline_->pj.get();
  proj_errno_reset(pj);
  pipeline_->context.clear();
  const PJ_COORD c = proj_trans(pj, PJ_FWD, proj_coord(lon_deg, lat_deg, h_m, 0));
  if (!std::isfinite(c.xyz.x) || c.xyz.x == HUGE_VAL) {
    std::ostringstream message;
    message << who << ": PROJ failed for lat=" << lat_deg << " lon=" << lon_deg << " h=" << h_m
            << ": " << pipeline_->context.error(pj);
    throw std::invalid_argument(message.str());
  }
  return {c.enu.e, c.enu.n, c.enu.u};
}

}  // namespace traverse::geo
