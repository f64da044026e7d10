#pragma once
// The query parameters of OGC API – Features (Part 1 core, Part 2 CRS) as Traverse reads them:
// limit, offset, bbox and bbox-crs, datetime, crs, f and the property filters. Pure parsing, no
// store: every bad value throws ParamError naming the parameter and what was expected.
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/crs_offer.hpp"

namespace traverse::server::oapif {

struct ParamError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Page sizes: the OpenAPI document declares both (QGIS and GDAL size their pages from them).
inline constexpr std::int64_t kDefaultLimit = 100;
inline constexpr std::int64_t kMaxLimit = 10000;

// A positive integer; above kMaxLimit it is clamped (Part 1 recommends no error there).
std::int64_t parse_limit(std::string_view text);
// A non-negative integer: the rows skipped (the `next` links carry it).
std::int64_t parse_offset(std::string_view text);

// "x1,y1,x2,y2" or "x1,y1,z1,x2,y2,z2" in the axis order of its CRS; heights are dropped.
// Returns {x1, y1, x2, y2} as sent (the corners are checked once the axes are known).
std::array<double, 4> parse_bbox(std::string_view text);

// RFC 3339 instants ("2026-11-20T09:30:00Z"), dates (a whole UTC day) and intervals
// "a/b", "../b", "a/..", "/b", "a/" (open ends). Unix seconds, both ends inclusive.
struct TimeInterval {
  std::optional<double> from, to;
};
TimeInterval parse_datetime(std::string_view text);

// The offered CRS (crs_offer.hpp's find_service_crs) of a URI or safe CURIE. Throws ParamError
// naming `parameter` and the URIs offered.
const ServiceCrs& crs_from_uri(std::string_view text, std::string_view parameter);

// The /items query, validated. Property filters are "name=value" with a name from
// `property_names`; any other parameter (bar "token", the authentication) is an error.
struct ItemsParams {
  std::int64_t limit = kDefaultLimit;
  std::int64_t offset = 0;
  std::optional<std::array<double, 4>> bbox;  // as sent, in bbox_crs axis order
  const ServiceCrs* bbox_crs = nullptr;       // CRS84 unless bbox-crs was given
  std::optional<TimeInterval> datetime;
  const ServiceCrs* crs = nullptr;  // CRS84 unless crs was given
  std::vector<std::pair<std::string, std::string>> properties;
};
ItemsParams parse_items_params(const std::vector<std::pair<std::string, std::string>>& query,
                               const std::vector<std::string>& property_names);

// `f` on every resource: absent or "json"; anything else throws ParamError.
void check_format(const std::vector<std::pair<std::string, std::string>>& query);

// A bbox as sent in CRS84 or EPSG:4326, as min_lon, min_lat, max_lon, max_lat (the order of the
// store's filter). Throws ParamError for swapped corners, latitudes beyond ±90, a box across the
// antimeridian, or another CRS (projected boxes go through the inverse transform: ogc/items.cpp).
std::array<double, 4> bbox_to_lon_lat(const std::array<double, 4>& sent, const ServiceCrs& crs);

}  // namespace traverse::server::oapif
