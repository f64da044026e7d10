#include "server/wfs/crs.hpp"

#include <proj.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include "base/ascii.hpp"
#include "geo/crs.hpp"
#include "server/wfs/exception.hpp"

namespace traverse::server {
namespace {

std::optional<int> code_of(std::string_view digits) {
  if (digits.empty() || digits.size() > 9) return std::nullopt;
  int v = 0;
  for (const char c : digits) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

bool is_crs84(std::string_view s) {
  return s == "CRS:84" || s == "CRS84" || s == "OGC:CRS84" ||
         base::istarts_with(s, "urn:ogc:def:crs:OGC:1.3:CRS84") ||
         base::istarts_with(s, "urn:ogc:def:crs:OGC::CRS84") ||
         base::istarts_with(s, "http://www.opengis.net/def/crs/OGC/1.3/CRS84");
}

}  // namespace

bool epsg_northing_first(int epsg) {
  if (epsg == 4326) return true;
  if (epsg == 3857 || epsg == 2056 || (epsg > 32600 && epsg <= 32660) ||
      (epsg > 32700 && epsg <= 32760))
    return false;
  static std::mutex mutex;
  static std::map<int, bool> known;
  const std::lock_guard lock(mutex);
  if (const auto it = known.find(epsg); it != known.end()) return it->second;
  bool north = false, known_code = false;
  PJ_CONTEXT* ctx = proj_context_create();
  if (PJ* crs = proj_create(ctx, ("EPSG:" + std::to_string(epsg)).c_str())) {
    known_code = true;
    PJ* horizontal = proj_get_type(crs) == PJ_TYPE_COMPOUND_CRS ? proj_crs_get_sub_crs(ctx, crs, 0)
                                                                : proj_clone(ctx, crs);
    if (horizontal) {
      if (PJ* cs = proj_crs_get_coordinate_system(ctx, horizontal)) {
        const char* direction = nullptr;
        if (proj_cs_get_axis_info(ctx, cs, 0, nullptr, nullptr, &direction, nullptr, nullptr,
                                  nullptr, nullptr) &&
            direction)
          north = std::string_view(direction) == "north" || std::string_view(direction) == "south";
        proj_destroy(cs);
      }
      proj_destroy(horizontal);
    }
    proj_destroy(crs);
  }
  proj_context_destroy(ctx);
  // Only codes PROJ knows are kept (a few thousand): a request may name any of a billion.
  if (known_code) known[epsg] = north;
  return north;
}

std::optional<CrsName> parse_crs_name(std::string_view s) {
  s = base::trim(s, base::kCSpace);
  if (is_crs84(s)) return CrsName{4326, false};
  auto after_last = [&](char sep) { return s.substr(s.rfind(sep) + 1); };
  if (base::istarts_with(s, "EPSG:")) {
    if (auto c = code_of(s.substr(5))) return CrsName{*c, false};
    return std::nullopt;
  }
  if (base::istarts_with(s, "http://www.opengis.net/gml/srs/epsg.xml#")) {
    if (auto c = code_of(after_last('#'))) return CrsName{*c, false};
    return std::nullopt;
  }
  if (base::istarts_with(s, "urn:ogc:def:crs:EPSG:") ||
      base::istarts_with(s, "urn:x-ogc:def:crs:EPSG:")) {
    if (auto c = code_of(after_last(':'))) return CrsName{*c, epsg_northing_first(*c)};
    return std::nullopt;
  }
  if (base::istarts_with(s, "http://www.opengis.net/def/crs/EPSG/") ||
      base::istarts_with(s, "https://www.opengis.net/def/crs/EPSG/")) {
    if (auto c = code_of(after_last('/'))) return CrsName{*c, epsg_northing_first(*c)};
    return std::nullopt;
  }
  return std::nullopt;
}

std::string crs_urn(int epsg) {
  return "urn:ogc:def:crs:EPSG::" + std::to_string(epsg);
}

struct CrsMapper::Impl {
  geo::CrsTransform transform;
};

CrsMapper::CrsMapper(int epsg) : epsg_(epsg) {
  if (epsg == 4326) return;
  impl_ = std::make_unique<Impl>(Impl{geo::CrsTransform("EPSG:" + std::to_string(epsg))});
  geographic_ = impl_->transform.is_geographic();
}

CrsMapper::~CrsMapper() = default;
CrsMapper::CrsMapper(CrsMapper&&) noexcept = default;
CrsMapper& CrsMapper::operator=(CrsMapper&&) noexcept = default;

std::array<double, 2> CrsMapper::forward(double lon, double lat) const {
  if (!impl_) return {lon, lat};
  const geo::Xy xy = impl_->transform.forward(lat, lon);
  return {xy.x, xy.y};
}

std::array<double, 2> CrsMapper::to_wgs84(double x, double y) const {
  if (!impl_) return {x, y};
  const geo::LatLon p = impl_->transform.inverse(x, y);
  return {p.lon_deg, p.lat_deg};
}

db::Filter CrsMapper::box_filter(const std::array<double, 4>& b, const std::string& column) const {
  db::Filter f;
  f.column = column;
  f.kind = db::Filter::Kind::bbox;
  if (!impl_) {
    f.bbox = b;
    return f;
  }
  constexpr int kSteps = 16;  // per edge
  std::vector<std::array<double, 2>> ring;
  ring.reserve(4 * kSteps);
  const std::array<std::array<double, 2>, 5> corners = {
      {{b[0], b[1]}, {b[2], b[1]}, {b[2], b[3]}, {b[0], b[3]}, {b[0], b[1]}}};
  for (int edge = 0; edge < 4; ++edge)
    for (int i = 0; i < kSteps; ++i) {
      const double u = double(i) / kSteps;
      const auto& [x0, y0] = corners[edge];
      const auto& [x1, y1] = corners[edge + 1];
      ring.push_back(to_wgs84(x0 + u * (x1 - x0), y0 + u * (y1 - y0)));
    }
  f.bbox = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (const auto& [lon, lat] : ring)
    f.bbox = {std::min(f.bbox[0], lon), std::min(f.bbox[1], lat), std::max(f.bbox[2], lon),
              std::max(f.bbox[3], lat)};
  // Another datum's lon/lat is a box still, up to the datum shift; so is a Mercator box (its
  // outline lies on its envelope): the R-tree alone answers those.
  constexpr double kOnEdgeDeg = 1e-9;
  const bool boxed = std::all_of(ring.begin(), ring.end(), [&](const std::array<double, 2>& p) {
    return std::abs(p[0] - f.bbox[0]) < kOnEdgeDeg || std::abs(p[0] - f.bbox[2]) < kOnEdgeDeg ||
           std::abs(p[1] - f.bbox[1]) < kOnEdgeDeg || std::abs(p[1] - f.bbox[3]) < kOnEdgeDeg;
  });
  if (geographic_ || boxed) return f;
  f.kind = db::Filter::Kind::intersects;
  f.shape.type = db::Shape::Type::polygon;
  f.shape.parts = {std::move(ring)};
  return f;
}

db::Filter bbox_filter(const std::array<double, 4>& n, const CrsName& crs,
                       const std::vector<int>& offered, const std::string& locator,
                       const std::string& column) {
  if (std::find(offered.begin(), offered.end(), crs.epsg) == offered.end())
    throw WfsException("InvalidParameterValue", locator,
                       locator + ": EPSG:" + std::to_string(crs.epsg) +
                           " is not offered (see OtherCRS in the capabilities)");
  std::array<double, 4> box =
      crs.northing_first ? std::array<double, 4>{n[1], n[0], n[3], n[2]} : n;
  if (!(box[0] <= box[2] && box[1] <= box[3]))
    throw WfsException(
        "InvalidParameterValue", locator,
        locator + ": the lower corner must not exceed the upper corner" +
            std::string(crs.northing_first ? " (axis order: northing/latitude first)"
                                           : " (axis order: easting/longitude first)"));
  try {
    return CrsMapper(crs.epsg).box_filter(box, column);
  } catch (const std::invalid_argument& e) {
    throw WfsException("InvalidParameterValue", locator, locator + ": " + e.what());
  }
}

}  // namespace traverse::server
