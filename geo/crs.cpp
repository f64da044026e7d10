// WGS84 → any CRS through PROJ's own choice of operation (proj_create_crs_to_crs, as cs2cs does),
// with axes normalised for maps; meridian convergence from PROJ's projection factors.
#include "geo/crs.hpp"

#include <proj.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "base/ascii.hpp"
#include "geo/proj_context.hpp"

namespace traverse::geo {
namespace {

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

bool is_utm_keyword(std::string_view crs) {
  if (crs.size() != 3) return false;
  const auto upper = [](char c) { return c >= 'a' && c <= 'z' ? char(c - 'a' + 'A') : c; };
  return upper(crs[0]) == 'U' && upper(crs[1]) == 'T' && upper(crs[2]) == 'M';
}

// A CRS given by its name ("WGS 84 / UTM zone 32N"), not by a code, a URN, a PROJ string, WKT or
// PROJJSON.
bool is_bare_name(std::string_view crs) {
  return crs.find_first_of(":[{=") == std::string_view::npos;
}

// A bare PROJ string ("+proj=utm +zone=32") describes an operation to PROJ; as a target CRS it
// is meant as one.
std::string as_crs_definition(std::string definition) {
  if (definition.find("+proj=") != std::string::npos &&
      definition.find("type=crs") == std::string::npos) {
    definition += " +type=crs";
  }
  return definition;
}

// Removes "+key=value" from a PROJ string.
void erase_parameter(std::string& proj_string, std::string_view key) {
  const auto at = proj_string.find(key);
  if (at == std::string::npos) return;
  const auto end = proj_string.find(' ', at);
  proj_string.erase(at, end == std::string::npos ? std::string::npos : end - at);
}

void require_position(const char* who, double lat_deg, double lon_deg) {
  if (lat_deg >= -90.0 && lat_deg <= 90.0 && std::isfinite(lon_deg)) return;
  std::ostringstream message;
  message << who << ": expected a latitude in [-90, 90] and a finite longitude (degrees), got lat="
          << lat_deg << " lon=" << lon_deg;
  throw std::invalid_argument(message.str());
}

const char* describe(PJ_TYPE type) {
  switch (type) {
    case PJ_TYPE_GEOCENTRIC_CRS:
      return "a geocentric CRS";
    case PJ_TYPE_VERTICAL_CRS:
      return "a vertical CRS";
    case PJ_TYPE_TEMPORAL_CRS:
      return "a temporal CRS";
    case PJ_TYPE_ENGINEERING_CRS:
      return "an engineering CRS";
    default:
      return "not a geographic or projected CRS";
  }
}

std::string name_of(const PJ* pj) {
  const char* name = proj_get_name(pj);
  return name ? name : "";
}

// Letters, digits and '_' (an authority: EPSG, OGC, IAU_2015, ESRI), plus '.' and '-' in a code.
bool is_token(std::string_view s, bool code) {
  if (s.empty() || s.size() > 32) return false;
  return std::all_of(s.begin(), s.end(), [&](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' ||
           (code && (c == '.' || c == '-'));
  });
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  for (std::size_t at = 0;;) {
    const auto next = s.find(sep, at);
    out.push_back(
        s.substr(at, next == std::string_view::npos ? std::string_view::npos : next - at));
    if (next == std::string_view::npos) return out;
    at = next + 1;
  }
}

}  // namespace

std::string request_crs(std::string_view text) {
  text = base::trim(text, base::kCSpace);
  const std::string shown = "'" + std::string(text.substr(0, 80)) + (text.size() > 80 ? "…'" : "'");
  const std::string expected =
      "expected a CRS of PROJ's database as AUTH:CODE (EPSG:2056, OGC:CRS84), its URN "
      "(urn:ogc:def:crs:EPSG::2056) or URI (http://www.opengis.net/def/crs/EPSG/0/2056), or UTM";
  if (is_utm_keyword(text)) return "UTM";
  if (base::iequals(text, "CRS84") || base::iequals(text, "CRS:84")) return "OGC:CRS84";
  // The authority and the code, from whichever form.
  std::string_view auth, code;
  if (base::istarts_with(text, "urn:ogc:def:crs:") ||
      base::istarts_with(text, "urn:x-ogc:def:crs:")) {
    const auto parts = split(text.substr(text.find(":crs:") + 5), ':');  // AUTH[:VERSION]:CODE
    if (parts.size() == 2 || parts.size() == 3) auth = parts.front(), code = parts.back();
  } else if (base::istarts_with(text, "http://www.opengis.net/def/crs/") ||
             base::istarts_with(text, "https://www.opengis.net/def/crs/")) {
    const auto parts = split(text.substr(text.find("/def/crs/") + 9), '/');  // AUTH/VERSION/CODE
    if (parts.size() == 3) auth = parts.front(), code = parts.back();
  } else if (const auto parts = split(text, ':'); parts.size() == 2) {
    auth = parts[0], code = parts[1];
  }
  if (!is_token(auth, false) || !is_token(code, true))
    throw std::invalid_argument(shown + " is not a CRS name this service reads: " + expected +
                                "; PROJ strings, WKT and file names are not accepted");
  const std::string name = std::string(auth) + ":" + std::string(code);
  detail::ProjContext context;
  PJ_CONTEXT* ctx = context.get();
  const detail::Pj crs(proj_create_from_database(
      ctx, std::string(auth).c_str(), std::string(code).c_str(), PJ_CATEGORY_CRS, false, nullptr));
  if (!crs) throw std::invalid_argument(shown + " is not a CRS in PROJ's database; " + expected);
  // Another body's CRS has no transformation from WGS84: refused here with a reason.
  detail::Pj horizontal(proj_get_type(crs.get()) == PJ_TYPE_COMPOUND_CRS
                            ? proj_crs_get_sub_crs(ctx, crs.get(), 0)
                            : proj_clone(ctx, crs.get()));
  if (horizontal) {
    const detail::Pj ellipsoid(proj_get_ellipsoid(ctx, horizontal.get()));
    const char* body = ellipsoid ? proj_get_celestial_body_name(ctx, ellipsoid.get()) : nullptr;
    if (body && std::string_view(body) != "Earth")
      throw std::invalid_argument(shown + " (\"" + name_of(crs.get()) + "\") is a CRS of " + body +
                                  "; the features are on the Earth");
  }
  return name;
}

std::string utm_crs_for(double lat_deg, double lon_deg) {
  require_position("utm_crs_for", lat_deg, lon_deg);
  const double lon = std::fmod(std::fmod(lon_deg + 180.0, 360.0) + 360.0, 360.0);  // [0, 360)
  const int zone = std::min(60, int(std::floor(lon / 6.0)) + 1);
  return (lat_deg >= 0 ? "EPSG:326" : "EPSG:327") + std::string(zone < 10 ? "0" : "") +
         std::to_string(zone);
}

struct CrsTransform::Projection {
  std::string definition;
  bool geographic = false;
  detail::ProjContext context;  // declared before the PJs, so destroyed after them
  detail::Pj crs;               // the target, as given
  detail::Pj horizontal;        // its geographic or projected part
  detail::Pj to_crs;            // WGS84 (lon, lat) → (x, y)
  detail::Pj to_base;           // WGS84 (lon, lat) → the projected CRS's own geographic CRS
  detail::Pj projection;        // the bare map projection, for proj_factors
  // Radians per unit of the base CRS's (lon, lat): proj_factors wants radians, longitude counted
  // from the base CRS's own prime meridian (see below).
  double angle_unit_rad = kRadiansPerDegree;
  double base_e2 = 0;  // squared eccentricity of the base CRS's ellipsoid

  [[noreturn]] void fail(const std::string& what, const PJ* pj = nullptr) const {
    throw std::invalid_argument("CrsTransform(\"" + definition + "\"): " + what +
                                ": PROJ says: " + context.error(pj));
  }

  PJ* transformation_to(const PJ* target, const char* what) {
    PJ_CONTEXT* ctx = context.get();
    const detail::Pj wgs84(proj_create(ctx, "EPSG:4326"));
    if (!wgs84) fail("cannot create EPSG:4326");
    const detail::Pj op(proj_create_crs_to_crs_from_pj(ctx, wgs84.get(), target, nullptr, nullptr));
    if (!op) fail(std::string("no transformation from WGS84 to ") + what);
    PJ* normalised = proj_normalize_for_visualization(ctx, op.get());
    if (!normalised)
      fail(std::string("cannot normalise the axes of the transformation to ") + what);
    return normalised;
  }
};

CrsTransform::CrsTransform(std::string_view crs) : CrsTransform(crs, NAN, NAN) {}

CrsTransform::CrsTransform(std::string_view crs, double ref_lat_deg, double ref_lon_deg)
    : projection_(std::make_unique<Projection>()) {
  Projection& p = *projection_;
  PJ_CONTEXT* ctx = p.context.get();
  if (is_utm_keyword(crs)) {
    if (!(ref_lat_deg >= -90.0 && ref_lat_deg <= 90.0 && std::isfinite(ref_lon_deg))) {
      std::ostringstream message;
      message << "CrsTransform(\"" << crs << "\"): \"UTM\" means the zone of a reference point, "
              << "which must have a latitude in [-90, 90] and a finite longitude, got lat="
              << ref_lat_deg << " lon=" << ref_lon_deg;
      throw std::invalid_argument(message.str());
    }
    p.definition = utm_crs_for(ref_lat_deg, ref_lon_deg);
  } else {
    p.definition = std::string(crs);
  }
  if (p.definition.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw std::invalid_argument(
        "CrsTransform: the CRS string is empty; expected e.g. "
        "\"EPSG:2056\", \"OGC:CRS84\", \"UTM\" or a PROJ string");
  }

  p.crs.reset(proj_create(ctx, as_crs_definition(p.definition).c_str()));
  if (!p.crs) p.fail("unknown CRS");
  if (is_bare_name(p.definition) && !base::iequals(name_of(p.crs.get()), p.definition)) {
    // PROJ takes a name it does not know for the first CRS whose name contains it ("FOO" is
    // Amersfoort): a mistyped CRS must not silently become another one.
    const char* authority = proj_get_id_auth_name(p.crs.get(), 0);
    const char* code = proj_get_id_code(p.crs.get(), 0);
    std::string nearest = "\"" + name_of(p.crs.get()) + "\"";
    if (authority && code) nearest += std::string(" (") + authority + ":" + code + ")";
    throw std::invalid_argument("CrsTransform(\"" + p.definition +
                                "\"): no CRS has that name (the nearest PROJ finds is " + nearest +
                                "); give a code such as EPSG:2056, or the exact name");
  }
  if (!proj_is_crs(p.crs.get())) p.fail("this is not a CRS but an operation");

  // The horizontal part: inside a bound CRS (one carrying +towgs84) and of a compound one.
  p.horizontal.reset(proj_clone(ctx, p.crs.get()));
  for (;;) {
    const PJ_TYPE type = proj_get_type(p.horizontal.get());
    if (type == PJ_TYPE_BOUND_CRS) {
      p.horizontal.reset(proj_get_source_crs(ctx, p.horizontal.get()));
    } else if (type == PJ_TYPE_COMPOUND_CRS) {
      p.horizontal.reset(proj_crs_get_sub_crs(ctx, p.horizontal.get(), 0));
    } else {
      break;
    }
    if (!p.horizontal) p.fail("cannot find the horizontal part of the CRS");
  }
  const PJ_TYPE type = proj_get_type(p.horizontal.get());
  p.geographic = type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_GEOGRAPHIC_3D_CRS;
  if (!p.geographic && type != PJ_TYPE_PROJECTED_CRS) {
    throw std::invalid_argument("CrsTransform(\"" + p.definition + "\"): PROJ reads it as " +
                                describe(type) + " (\"" + name_of(p.horizontal.get()) +
                                "\"); expected a geographic or projected CRS");
  }

  p.to_crs.reset(p.transformation_to(p.crs.get(), "the CRS"));
  if (p.geographic) return;

  const detail::Pj base(proj_crs_get_geodetic_crs(ctx, p.horizontal.get()));
  if (!base) p.fail("cannot find the geographic CRS the projection is based on");
  p.to_base.reset(p.transformation_to(base.get(), "the projection's geographic CRS"));
  const detail::Pj cs(proj_crs_get_coordinate_system(ctx, base.get()));
  double unit = 0;
  if (!cs || !proj_cs_get_axis_info(ctx, cs.get(), 0, nullptr, nullptr, nullptr, &unit, nullptr,
                                    nullptr, nullptr)) {
    p.fail("cannot read the angular unit of the projection's geographic CRS");
  }
  p.angle_unit_rad = unit;
  const detail::Pj ellipsoid(proj_get_ellipsoid(ctx, base.get()));
  double semi_major = 0, semi_minor = 0;
  if (!ellipsoid ||
      !proj_ellipsoid_get_parameters(ctx, ellipsoid.get(), &semi_major, &semi_minor, nullptr,
                                     nullptr) ||
      !(semi_major > 0)) {
    p.fail("cannot read the ellipsoid of the projection's geographic CRS");
  }
  p.base_e2 = 1.0 - (semi_minor * semi_minor) / (semi_major * semi_major);
  // proj_factors accepts the projected CRS itself but rebuilds its operation on every call
  // (milliseconds); the projection alone, from the CRS's PROJ string, takes a microsecond.
  if (const char* s = proj_as_proj_string(ctx, p.horizontal.get(), PJ_PROJ_5, nullptr)) {
    std::string projection = s;
    erase_parameter(projection, "+type=");
    // PROJ 9.1's proj_factors skips the prime-meridian shift (+pm=paris gives the convergence
    // of Greenwich longitudes); without +pm, longitudes from the base CRS's own meridian are
    // right for any PROJ version.
    erase_parameter(projection, "+pm=");
    p.projection.reset(proj_create(ctx, projection.c_str()));
  }
  p.context.clear();  // a CRS without a PROJ string is no error: proj_factors takes it as is
}

CrsTransform::~CrsTransform() = default;
CrsTransform::CrsTransform(CrsTransform&&) noexcept = default;
CrsTransform& CrsTransform::operator=(CrsTransform&&) noexcept = default;

Xy CrsTransform::forward(double lat_deg, double lon_deg) const {
  require_position("CrsTransform::forward", lat_deg, lon_deg);
  Projection& p = *projection_;
  PJ* pj = p.to_crs.get();
  proj_errno_reset(pj);
  p.context.clear();
  const PJ_COORD c = proj_trans(pj, PJ_FWD, proj_coord(lon_deg, lat_deg, 0, 0));
  if (c.xy.x == HUGE_VAL || !std::isfinite(c.xy.x) || !std::isfinite(c.xy.y)) {
    std::ostringstream message;
    message << "cannot transform lat=" << lat_deg << " lon=" << lon_deg;
    p.fail(message.str(), pj);
  }
  return {c.xy.x, c.xy.y};
}

LatLon CrsTransform::inverse(double x, double y) const {
  Projection& p = *projection_;
  if (!std::isfinite(x) || !std::isfinite(y)) {
    std::ostringstream message;
    message << "CrsTransform::inverse: expected finite coordinates, got x=" << x << " y=" << y;
    throw std::invalid_argument(message.str());
  }
  PJ* pj = p.to_crs.get();
  proj_errno_reset(pj);
  p.context.clear();
  const PJ_COORD c = proj_trans(pj, PJ_INV, proj_coord(x, y, 0, 0));
  if (c.lp.lam == HUGE_VAL || !std::isfinite(c.lp.lam) || !std::isfinite(c.lp.phi) ||
      std::abs(c.lp.phi) > 90.0) {
    std::ostringstream message;
    message << "cannot transform x=" << x << " y=" << y << " back to WGS84";
    p.fail(message.str(), pj);
  }
  return {c.lp.phi, c.lp.lam};  // normalised for visualisation: (lon, lat) in degrees
}

bool CrsTransform::is_geographic() const {
  return projection_->geographic;
}

std::string CrsTransform::name() const {
  return name_of(projection_->crs.get());
}

std::string CrsTransform::definition() const {
  return projection_->definition;
}

int CrsTransform::epsg_code() const {
  const PJ* crs = projection_->crs.get();
  const char* authority = proj_get_id_auth_name(crs, 0);
  const char* code = proj_get_id_code(crs, 0);
  if (!authority || !code || std::string_view(authority) != "EPSG") return 0;
  try {
    return std::stoi(code);
  } catch (const std::exception&) {
    return 0;
  }
}

std::string CrsTransform::wkt() const {
  Projection& p = *projection_;
  p.context.clear();
  const char* wkt = proj_as_wkt(p.context.get(), p.crs.get(), PJ_WKT1_GDAL, nullptr);
  if (!wkt) p.fail("cannot be written as WKT 1");
  return wkt;
}

double CrsTransform::meridian_convergence_deg(double lat_deg, double lon_deg) const {
  require_position("CrsTransform::meridian_convergence_deg", lat_deg, lon_deg);
  Projection& p = *projection_;
  if (p.geographic) return 0.0;
  p.context.clear();
  // (λ, φ) in radians of the projection's own geographic CRS, longitude from its prime meridian.
  const auto to_base = [&](double lat, double lon) {
    PJ* pj = p.to_base.get();
    proj_errno_reset(pj);
    const PJ_COORD c = proj_trans(pj, PJ_FWD, proj_coord(lon, lat, 0, 0));
    if (c.lp.lam == HUGE_VAL || !std::isfinite(c.lp.lam) || !std::isfinite(c.lp.phi)) {
      std::ostringstream message;
      message << "cannot take lat=" << lat << " lon=" << lon
              << " to the projection's geographic CRS";
      p.fail(message.str(), pj);
    }
    return PJ_LP{c.lp.lam * p.angle_unit_rad, c.lp.phi * p.angle_unit_rad};
  };
  const PJ_LP base = to_base(lat_deg, lon_deg);

  PJ* factors_of = p.projection ? p.projection.get() : p.horizontal.get();
  proj_errno_reset(factors_of);
  const PJ_FACTORS f = proj_factors(factors_of, proj_coord(base.lam, base.phi, 0, 0));
  if (proj_errno(factors_of) != 0) {
    std::ostringstream message;
    message << "no projection factors at lat=" << lat_deg << " lon=" << lon_deg;
    p.fail(message.str(), factors_of);
  }

  // proj_factors measures from the meridian of the projection's datum; WGS84 north lies at an
  // azimuth δ from it, as the datum shift turns the polar axis (δ = 0 on WGS84, 1e-3° on OSGB36).
  // Read δ off the image of a 2 m WGS84 meridian arc: tan δ = N cos φ dλ / (M dφ).
  const double step_deg = 1e-5;
  const PJ_LP north = to_base(std::min(lat_deg + step_deg, 90.0), lon_deg);
  const PJ_LP south = to_base(std::max(lat_deg - step_deg, -90.0), lon_deg);
  const double sin_phi = std::sin(base.phi);
  const double n_over_m = (1.0 - p.base_e2 * sin_phi * sin_phi) / (1.0 - p.base_e2);
  const double dlam = std::remainder(north.lam - south.lam, 2.0 * std::numbers::pi);
  const double delta = std::atan2(n_over_m * std::cos(base.phi) * dlam, north.phi - south.phi);

  // A WGS84 azimuth α is α + δ on the datum, α + δ − γ_projection on the grid.
  return (f.meridian_convergence - delta) / kRadiansPerDegree;
}

}  // namespace traverse::geo
