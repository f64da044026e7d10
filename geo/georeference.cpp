#include "geo/georeference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "geo/crs.hpp"
#include "geo/local_tangent_plane.hpp"

namespace traverse::geo {

namespace {

struct Cov {
  double ee, nn, en;
};

// Relative to the anchor: the increments between the anchor and the step, whichever comes first
// (the propagation sums independent increments), plus the anchor's own uncertainty.
Cov relative_covariance(const engine::Step& s, const engine::Anchor& a) {
  const double sa = a.sigma_m * a.sigma_m;
  return {std::abs(s.var_e - a.var_e) + sa, std::abs(s.var_n - a.var_n) + sa,
          (s.var_e >= a.var_e ? s.cov_en - a.cov_en : a.cov_en - s.cov_en)};
}

// Σ into grid axes turned by −γ from true north: R Σ Rᵀ.
Cov rotated(Cov c, double rotate_rad) {
  if (rotate_rad == 0) return c;
  const double cr = std::cos(rotate_rad), sr = std::sin(rotate_rad);
  const double ee = cr * cr * c.ee - 2 * cr * sr * c.en + sr * sr * c.nn;
  const double nn = sr * sr * c.ee + 2 * cr * sr * c.en + cr * cr * c.nn;
  const double en = cr * sr * (c.ee - c.nn) + (cr * cr - sr * sr) * c.en;
  return {ee, nn, en};
}

void set_sigma(PlacedPoint& p, Cov c, double rotate_rad) {
  c = rotated(c, rotate_rad);
  p.sigma_e_m = std::sqrt(std::max(c.ee, 0.0));
  p.sigma_n_m = std::sqrt(std::max(c.nn, 0.0));
  const double d = p.sigma_e_m * p.sigma_n_m;
  p.rho_en = d > 0 ? std::clamp(c.en / d, -1.0, 1.0) : 0.0;
}

}  // namespace

void to_grid_axes(double& sigma_e_m, double& sigma_n_m, double& rho_en, double gamma_deg) {
  PlacedPoint p;
  set_sigma(p, {sigma_e_m * sigma_e_m, sigma_n_m * sigma_n_m, rho_en * sigma_e_m * sigma_n_m},
            gamma_deg * std::numbers::pi / 180);
  sigma_e_m = p.sigma_e_m;
  sigma_n_m = p.sigma_n_m;
  rho_en = p.rho_en;
}

Placement place(const std::vector<engine::Step>& steps, const engine::Anchor& anchor,
                const std::string& crs) {
  Placement out;
  out.steps.reserve(steps.size());
  const bool georef = anchor.kind != engine::Anchor::Kind::none && std::isfinite(anchor.lat) &&
                      std::isfinite(anchor.lon);
  out.georeferenced = georef;
  if (!georef) {
    out.crs = "local";
    out.crs_name = "local east/north metres from the start (no control point or trusted fix)";
    for (const auto& s : steps) {
      PlacedPoint p;
      p.lat = p.lon = std::numeric_limits<double>::quiet_NaN();
      p.x = s.e_m;
      p.y = s.n_m;
      p.azimuth_deg = s.azimuth_deg;
      set_sigma(p, {s.var_e, s.var_n, s.cov_en}, 0);
      out.steps.push_back(p);
    }
    return out;
  }
  const double h0 = std::isfinite(anchor.alt) ? anchor.alt : 0.0;
  LocalTangentPlane ltp(anchor.lat, anchor.lon, h0);
  std::optional<CrsTransform> to_crs;
  if (!crs.empty()) to_crs.emplace(crs, anchor.lat, anchor.lon);
  const bool projected = to_crs && !to_crs->is_geographic();
  out.crs = to_crs ? to_crs->definition() : "EPSG:4326";
  out.crs_name = to_crs ? to_crs->name() : "WGS 84";
  out.epsg = to_crs ? to_crs->epsg_code() : 4326;

  auto put = [&](double e, double n, PlacedPoint& p) {
    const Geodetic g = ltp.to_geodetic(e - anchor.e_m, n - anchor.n_m, 0.0);
    p.lat = g.lat_deg;
    p.lon = g.lon_deg;
    p.h = g.h_m;
    if (to_crs) {
      const Xy xy = to_crs->forward(g.lat_deg, g.lon_deg);
      p.x = xy.x;
      p.y = xy.y;
    } else {
      p.x = g.lon_deg;
      p.y = g.lat_deg;
    }
    return projected ? to_crs->meridian_convergence_deg(g.lat_deg, g.lon_deg) : 0.0;
  };
  {
    const double gamma = put(0, 0, out.start);
    const double sa = anchor.sigma_m * anchor.sigma_m;
    set_sigma(out.start, {anchor.var_e + sa, anchor.var_n + sa, anchor.cov_en},
              gamma * std::numbers::pi / 180);
  }
  for (const auto& s : steps) {
    PlacedPoint p;
    const double gamma = put(s.e_m, s.n_m, p);
    p.azimuth_deg = std::fmod(s.azimuth_deg - gamma + 360.0, 360.0);
    set_sigma(p, relative_covariance(s, anchor), gamma * std::numbers::pi / 180);
    out.steps.push_back(p);
  }
  return out;
}

}  // namespace traverse::geo

#include <ctime>

#include "engine/validation.hpp"
#include "geo/magnetic_model.hpp"
#include "geo/start_position.hpp"

namespace traverse::geo {

std::optional<EarthField> earth_field_at(double lat, double lon, double height_m,
                                         double unix_time) {
  if (!wmm_reaches(unix_time)) return std::nullopt;
  if (!(height_m >= engine::kLowestAltitudeM && height_m <= engine::kHighestAltitudeM))
    return std::nullopt;
  const MagneticField f = wmm_field(lat, lon, height_m, decimal_year(unix_time));
  return EarthField{f.declination_deg, f.total_nt / 1000.0, f.inclination_deg};
}

std::string resolve_earth_field(const engine::Session& s, engine::EngineConfig& config) {
  const auto start = start_position(s);
  if (!start) return "no known position: magnetic declination not applied (azimuths are magnetic)";
  std::string note;
  double when;
  if (s.t0_unix) {
    when = *s.t0_unix + start->t;
  } else {
    when = static_cast<double>(std::time(nullptr));
    note = "session has no t0: declination for today's date";
  }
  if (!wmm_reaches(when)) {
    const YearSpan reach = wmm_reach();
    const std::string dated = has_decimal_year(when)
                                  ? "in " + std::to_string(static_cast<int>(decimal_year(when)))
                                  : "more than 3000 years from 1970";
    return "the walk is dated " + dated + ", outside the years the World Magnetic Model answers " +
           "for (" + std::to_string(static_cast<int>(reach.first)) + " to " +
           std::to_string(static_cast<int>(reach.last)) +
           "): magnetic declination not applied (azimuths are magnetic)";
  }
  const auto f = earth_field_at(start->lat_deg, start->lon_deg, start->height_m, when);
  if (!f)  // validate() refuses such heights first
    return "the start's height (" + std::to_string(start->height_m) +
           " m) is no walk's: magnetic declination not applied (azimuths are magnetic)";
  if (!config.calibration.declination_deg) config.declination_deg = f->declination_deg;
  config.field_strength_ut = f->strength_ut;
  config.field_dip_deg = f->dip_deg;
  return note;
}

}  // namespace traverse::geo
