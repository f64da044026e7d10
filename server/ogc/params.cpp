// Parsing the OGC API – Features query parameters.
#include "server/ogc/params.hpp"

#include <cmath>

#include "base/number.hpp"
#include "base/utc_time.hpp"

namespace traverse::server::oapif {
namespace {

std::string quoted(std::string_view s) {
  return "'" + std::string(s) + "'";
}

// A whole decimal integer, nullopt unless the text is one (no sign, spaces or fraction).
std::optional<std::int64_t> whole_number(std::string_view text) {
  if (text.empty() || text[0] == '+' || text[0] == '-') return std::nullopt;
  return base::parse_int64(text);
}

std::optional<double> finite_number(std::string_view text) {
  if (!text.empty() && text[0] == '+') text.remove_prefix(1);
  return base::parse_finite(text);
}

// One end of a datetime interval: an instant or a date; for a date, its first or last second.
double time_end(std::string_view text, bool upper) {
  if (text.size() == 10 && text[4] == '-' && text[7] == '-') {
    const auto y = whole_number(text.substr(0, 4));
    const auto m = whole_number(text.substr(5, 2));
    const auto d = whole_number(text.substr(8, 2));
    if (!y || !m || !d || *m < 1 || *m > 12 || *d < 1 || *d > 31)
      throw ParamError("datetime: " + quoted(text) + " is not a valid date (YYYY-MM-DD)");
    const double day = 86400.0 * static_cast<double>(base::days_from_civil(*y, static_cast<int>(*m),
                                                                           static_cast<int>(*d)));
    return upper ? day + 86399.999999 : day;
  }
  try {
    return base::parse_iso8601_utc(text);
  } catch (const std::exception& e) {
    throw ParamError(
        "datetime: expected an RFC 3339 instant (2026-11-20T09:30:00Z), a date "
        "(2026-11-20) or an interval of them (a/b, ../b, a/..), found " +
        quoted(text) + ": " + e.what());
  }
}

std::optional<double> open_or_time(std::string_view text, bool upper) {
  if (text.empty() || text == "..") return std::nullopt;
  return time_end(text, upper);
}

}  // namespace

std::int64_t parse_limit(std::string_view text) {
  const auto v = whole_number(text);
  if (!v || *v < 1)
    throw ParamError("limit: expected a whole number from 1 to " + std::to_string(kMaxLimit) +
                     ", found " + quoted(text));
  return std::min(*v, kMaxLimit);
}

std::int64_t parse_offset(std::string_view text) {
  const auto v = whole_number(text);
  if (!v) throw ParamError("offset: expected a whole number >= 0, found " + quoted(text));
  return *v;
}

std::array<double, 4> parse_bbox(std::string_view text) {
  std::vector<double> n;
  std::size_t pos = 0;
  while (true) {
    const auto comma = text.find(',', pos);
    const auto part = text.substr(pos, comma == std::string_view::npos ? text.npos : comma - pos);
    const auto v = finite_number(part);
    if (!v)
      throw ParamError(
          "bbox: expected 4 or 6 comma-separated numbers (minx,miny,maxx,maxy), "
          "found " +
          quoted(part) + " in " + quoted(text));
    n.push_back(*v);
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  if (n.size() != 4 && n.size() != 6)
    throw ParamError("bbox: expected 4 or 6 numbers, found " + std::to_string(n.size()) + " in " +
                     quoted(text));
  return n.size() == 4 ? std::array<double, 4>{n[0], n[1], n[2], n[3]}
                       : std::array<double, 4>{n[0], n[1], n[3], n[4]};
}

TimeInterval parse_datetime(std::string_view text) {
  const auto slash = text.find('/');
  if (slash == std::string_view::npos) {
    if (text.empty() || text == "..")
      throw ParamError("datetime: expected an instant, a date or an interval, found " +
                       quoted(text));
    return {time_end(text, false), time_end(text, true)};
  }
  const auto a = text.substr(0, slash), b = text.substr(slash + 1);
  if (b.find('/') != std::string_view::npos)
    throw ParamError("datetime: an interval has one '/', found " + quoted(text));
  TimeInterval t{open_or_time(a, false), open_or_time(b, true)};
  if (t.from && t.to && *t.from > *t.to)
    throw ParamError("datetime: the interval's start is after its end in " + quoted(text));
  return t;
}

const ServiceCrs& crs_from_uri(std::string_view text, std::string_view parameter) {
  if (const ServiceCrs* crs = find_service_crs(text)) return *crs;
  std::string offered;
  for (const auto& crs : service_crs()) offered += (offered.empty() ? "" : ", ") + crs.uri;
  throw ParamError(std::string(parameter) + ": " + quoted(text) +
                   " is not offered; expected one of " + offered);
}

void check_format(const std::vector<std::pair<std::string, std::string>>& query) {
  for (const auto& [k, v] : query)
    if (k == "f" && v != "json")
      throw ParamError("f: only 'json' is offered (GeoJSON for features), found " + quoted(v));
}

ItemsParams parse_items_params(const std::vector<std::pair<std::string, std::string>>& query,
                               const std::vector<std::string>& property_names) {
  ItemsParams p;
  p.crs = p.bbox_crs = &crs84();
  std::vector<std::string_view> seen;
  for (const auto& [k, v] : query) {
    for (const auto s : seen)
      if (s == k) throw ParamError(k + ": given more than once");
    seen.push_back(k);
    if (k == "limit") {
      p.limit = parse_limit(v);
    } else if (k == "offset") {
      p.offset = parse_offset(v);
    } else if (k == "bbox") {
      p.bbox = parse_bbox(v);
    } else if (k == "bbox-crs") {
      p.bbox_crs = &crs_from_uri(v, "bbox-crs");
    } else if (k == "crs") {
      p.crs = &crs_from_uri(v, "crs");
    } else if (k == "datetime") {
      p.datetime = parse_datetime(v);
    } else if (k == "f") {
      check_format({{k, v}});
    } else if (k == "token") {
      // the credentials (server/http/auth.hpp), not a query parameter
    } else {
      bool known = false;
      for (const auto& name : property_names) known = known || name == k;
      if (!known) {
        std::string names = "limit, offset, bbox, bbox-crs, crs, datetime, f";
        for (const auto& name : property_names) names += ", " + name;
        throw ParamError(quoted(k) + " is not a parameter of this resource; expected " + names);
      }
      p.properties.emplace_back(k, v);
    }
  }
  return p;
}

std::array<double, 4> bbox_to_lon_lat(const std::array<double, 4>& b, const ServiceCrs& crs) {
  if (!crs.wgs84)
    throw ParamError("bbox-crs: only " + crs84().uri + " and " + service_crs()[1].uri +
                     " are supported for bbox, found " + crs.uri);
  std::array<double, 4> lon_lat = crs.lat_first ? std::array<double, 4>{b[1], b[0], b[3], b[2]} : b;
  if (lon_lat[1] > lon_lat[3])
    throw ParamError("bbox: the lower corner's latitude exceeds the upper corner's");
  if (lon_lat[1] < -90 || lon_lat[3] > 90)
    throw ParamError("bbox: latitudes must lie within [-90, 90]");
  if (lon_lat[0] > lon_lat[2])
    throw ParamError(
        "bbox: a box crossing the antimeridian (min lon > max lon) is not "
        "supported; send two requests");
  return lon_lat;
}

}  // namespace traverse::server::oapif
