// /ogc/collections/{id}/items and /items/{fid}: GeoJSON written as text while the rows stream
// from the store (no document tree, no list of rows), geometries projected into the requested
// CRS. A large page goes onto the socket part by part as it is read; a small one is made whole
// (and cut at kMaxPageBytes, continued by its `next` link).
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "api/json_writer.hpp"
#include "base/number.hpp"
#include "base/utc_time.hpp"
#include "geo/crs.hpp"
#include "server/http/page_stream.hpp"
#include "server/ogc/oapif.hpp"
#include "server/ogc/params.hpp"
#include "server/wfs/crs.hpp"

namespace traverse::server::oapif {
namespace {

using api::JsonWriter;

// A page stops growing past this many bytes (its `next` link continues where it stopped).
constexpr std::size_t kMaxPageBytes = 16u << 20;

// From the stored lon/lat to the output CRS, in that CRS's axis order.
class Projector {
 public:
  explicit Projector(const ServiceCrs& crs) : crs_(crs) {
    if (!crs.wgs84) transform_.emplace(crs.proj);
  }
  // Appends "x,y" (no brackets).
  void append(std::string& out, std::int64_t fid, double lon, double lat) const {
    double x = lon, y = lat;
    if (transform_) {
      try {
        const geo::Xy p = transform_->forward(lat, lon);
        x = p.x;
        y = p.y;
      } catch (const std::invalid_argument& e) {
        throw ParamError("crs: feature " + std::to_string(fid) + " cannot be expressed in " +
                         crs_.uri + ": " + e.what());
      }
    }
    if (crs_.lat_first) std::swap(x, y);
    number(out, x);
    out += ',';
    number(out, y);
  }
  static void number(std::string& out, double v) {
    if (std::isfinite(v))
      JsonWriter::append_number(out, v);
    else
      out += "null";
  }

 private:
  const ServiceCrs& crs_;
  std::optional<geo::CrsTransform> transform_;
};

void append_geometry(std::string& out, const db::FeatureSchema& schema, const db::FeatureRow& row,
                     const Projector& projector) {
  if (row.coordinates.empty()) {
    out += "null";
    return;
  }
  const bool with_z = schema.geometry != db::GeometryKind::point;
  const auto position = [&](const std::array<double, 3>& p) {
    out += '[';
    projector.append(out, row.fid, p[0], p[1]);
    if (with_z) {
      out += ',';
      Projector::number(out, p[2]);
    }
    out += ']';
  };
  if (schema.geometry == db::GeometryKind::line_string_z) {
    out += R"({"type":"LineString","coordinates":[)";
    for (std::size_t i = 0; i < row.coordinates.size(); ++i) {
      if (i) out += ',';
      position(row.coordinates[i]);
    }
    out += "]}";
  } else {
    out += R"({"type":"Point","coordinates":)";
    position(row.coordinates.front());
    out += '}';
  }
}

// A real column's value keeps a decimal point ("500.0"), so that clients inferring the schema
// from the first page (GDAL's GeoJSON reader) see a Real, not an Integer.
void real_number(std::string& out, double v) {
  const std::size_t start = out.size();
  Projector::number(out, v);
  if (out.find_first_of(".eEn", start) == std::string::npos) out += ".0";
}

void append_value(std::string& out, const db::FeatureColumn& column, const db::FeatureValue& v) {
  using T = db::FeatureColumn::Type;
  if (const auto* i = std::get_if<std::int64_t>(&v)) {
    if (column.type == T::boolean)
      out += *i ? "true" : "false";
    else
      out += std::to_string(*i);
  } else if (const auto* d = std::get_if<double>(&v)) {
    if (column.type == T::datetime && std::isfinite(*d))
      JsonWriter::append_string(out, base::format_iso8601_utc(*d));
    else if (column.type == T::boolean)
      out += *d != 0 ? "true" : "false";
    else
      real_number(out, *d);
  } else if (const auto* s = std::get_if<std::string>(&v)) {
    JsonWriter::append_string(out, *s);
  } else {
    out += "null";
  }
}

// {"type":"Feature","id":…,"geometry":…,"properties":{…} — open: the caller closes it (after
// its links, if any).
void append_feature_open(std::string& out, const db::FeatureSchema& schema,
                         const db::FeatureRow& row, const Projector& projector) {
  out += R"({"type":"Feature","id":)";
  out += std::to_string(row.fid);
  out += R"(,"geometry":)";
  append_geometry(out, schema, row, projector);
  out += R"(,"properties":{)";
  for (std::size_t i = 0; i < schema.columns.size(); ++i) {
    if (i) out += ',';
    JsonWriter::append_string(out, schema.columns[i].name);
    out += ':';
    if (i < row.values.size())
      append_value(out, schema.columns[i], row.values[i]);
    else
      out += "null";
  }
  out += '}';
}

void append_link(std::string& out, bool& first, const std::string& href, const char* rel,
                 const char* type, const char* title) {
  if (!first) out += ',';
  first = false;
  out += R"({"href":)";
  JsonWriter::append_string(out, href);
  out += R"(,"rel":")";
  out += rel;
  out += R"(","type":")";
  out += type;
  out += R"(","title":)";
  JsonWriter::append_string(out, title);
  out += '}';
}

// The property filter's value as the column's type.
db::FeatureValue typed_value(const db::FeatureColumn& column, const std::string& text) {
  using T = db::FeatureColumn::Type;
  if (column.type == T::integer) {
    const auto v = base::parse_int64(text);
    if (!v) throw ParamError(column.name + ": expected a whole number, found '" + text + "'");
    return *v;
  }
  if (column.type == T::boolean) {
    if (text == "true" || text == "1") return std::int64_t{1};
    if (text == "false" || text == "0") return std::int64_t{0};
    throw ParamError(column.name + ": expected true or false, found '" + text + "'");
  }
  if (!column.values.empty() &&
      std::find(column.values.begin(), column.values.end(), text) == column.values.end()) {
    std::string expected;
    for (const auto& v : column.values) expected += (expected.empty() ? "" : ", ") + v;
    throw ParamError(column.name + ": expected one of " + expected + ", found '" + text + "'");
  }
  return text;
}

// A bbox in bbox-crs as the store's filter: a lon/lat box as it is; a projected one exactly, by
// its outline (CrsMapper::box_filter).
db::Filter box_filter(const std::array<double, 4>& sent, const ServiceCrs& crs,
                      const std::string& column) {
  if (crs.wgs84) {
    db::Filter f;
    f.kind = db::Filter::Kind::bbox;
    f.column = column;
    f.bbox = bbox_to_lon_lat(sent, crs);
    return f;
  }
  std::array<double, 4> b = sent;
  if (crs.lat_first) b = {sent[1], sent[0], sent[3], sent[2]};
  if (b[0] > b[2] || b[1] > b[3])
    throw ParamError("bbox: the lower corner exceeds the upper one in " + crs.uri);
  try {
    return CrsMapper(std::stoi(crs.proj.substr(crs.proj.find(':') + 1))).box_filter(b, column);
  } catch (const std::invalid_argument& e) {
    throw ParamError("bbox: the box cannot be expressed in longitude/latitude from " + crs.uri +
                     ": " + e.what());
  }
}

db::Filter all_of(std::vector<db::Filter> conditions) {
  if (conditions.empty()) return {};
  if (conditions.size() == 1) return std::move(conditions.front());
  db::Filter f;
  f.kind = db::Filter::Kind::and_;
  f.children = std::move(conditions);
  return f;
}

db::FeatureQuery items_query(const Collection& col, const ItemsParams& p) {
  const auto& schema = db::feature_schema(col.table);
  db::FeatureQuery q;
  q.table = col.table;
  q.start_index = p.offset;
  q.count = p.limit;
  std::vector<db::Filter> conditions;
  if (p.bbox) {
    conditions.push_back(box_filter(*p.bbox, *p.bbox_crs, schema.geometry_column));
  }
  if (p.datetime) {
    if (schema.time_column.empty())
      throw ParamError("datetime: the collection " + std::string(col.id) +
                       " has no time (its features carry only seconds since the session's "
                       "start)");
    db::Filter f;
    f.kind = db::Filter::Kind::during;
    f.column = schema.time_column;
    f.from_unix = p.datetime->from;
    f.to_unix = p.datetime->to;
    conditions.push_back(std::move(f));
  }
  for (const auto& [name, value] : p.properties) {
    if (name == "session_id") {
      q.session_id = value;
      continue;
    }
    for (const auto& column : schema.columns) {
      if (column.name != name) continue;
      db::Filter f;
      f.kind = db::Filter::Kind::compare;
      f.op = db::Filter::Op::eq;
      f.column = name;
      f.value = typed_value(column, value);
      conditions.push_back(std::move(f));
    }
  }
  q.filter = all_of(std::move(conditions));
  return q;
}

std::vector<std::pair<std::string, std::string>> with_offset(
    const std::vector<std::pair<std::string, std::string>>& query, std::int64_t offset) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& kv : query)
    if (kv.first != "offset") out.push_back(kv);
  out.emplace_back("offset", std::to_string(offset));
  return out;
}

std::vector<std::pair<std::string, std::string>> with_f_json(
    const std::vector<std::pair<std::string, std::string>>& query) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& kv : query)
    if (kv.first != "f") out.push_back(kv);
  out.emplace_back("f", "json");
  return out;
}

Response geojson(std::string body, const ServiceCrs& crs) {
  Response r;
  r.content_type = kGeoJson;
  r.body = std::move(body);
  r.headers.emplace_back("Content-Crs", "<" + crs.uri + ">");
  return r;
}

}  // namespace

Response items_page(const Context& c, const Request& r, const Collection& col) {
  const auto& schema = db::feature_schema(col.table);
  const ItemsParams p = parse_items_params(r.query, queryable_columns(col.table));
  db::FeatureQuery q = items_query(col, p);
  q.deadline = db::QueryDeadline::in(c.options.query_timeout_s);
  const db::FeatureReader& reader = c.store.features();
  const std::int64_t matched = reader.count_features(q);

  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const auto head = [&](std::int64_t n) {
    std::string out;
    out += R"({"type":"FeatureCollection","timeStamp":)";
    JsonWriter::append_string(out, base::format_iso8601_utc(std::floor(now)));
    out += R"(,"numberMatched":)";
    out += std::to_string(n);
    out += R"(,"features":[)";
    return out;
  };
  const std::string items = c.base_url + "/ogc/collections/" + std::string(col.id) + "/items";
  // What follows the features: their number and the links, `next` where this page stopped.
  const auto tail = [query = r.query, items, offset = p.offset](
                        std::string& out, std::int64_t n_matched, std::int64_t returned) {
    out += R"(],"numberReturned":)";
    out += std::to_string(returned);
    out += R"(,"links":[)";
    bool first = true;
    append_link(out, first, items + query_string(query), "self", kGeoJson, "This page");
    append_link(out, first, items + query_string(with_f_json(query)), "alternate",
                "application/json", "This page as JSON");
    if (offset + returned < n_matched && returned > 0)
      append_link(out, first, items + query_string(with_offset(query, offset + returned)), "next",
                  kGeoJson, "The next page");
    out += "]}";
  };

  if (worth_streaming(schema, std::min(p.limit, matched - std::min(p.offset, matched)))) {
    // Written as it is read, with no cap on its size; numberMatched is the cursor's, from the
    // snapshot its rows come from.
    auto cursor = reader.open_features(q);
    const std::int64_t snapshot_matched = cursor->matched();
    auto projector = std::make_shared<const Projector>(*p.crs);
    auto returned = std::make_shared<std::int64_t>(0);
    Response resp = geojson("", *p.crs);
    resp.stream = page_body(
        head(snapshot_matched), std::move(cursor),
        [projector, returned, s = &schema](std::string& out, const db::FeatureRow& row) {
          if ((*returned)++) out += ',';
          append_feature_open(out, *s, row, *projector);
          out += '}';
        },
        [tail, snapshot_matched, returned](std::string& out) {
          tail(out, snapshot_matched, *returned);
        });
    return resp;
  }

  const Projector projector(*p.crs);
  std::string out = head(matched);
  out.reserve(1u << 16);
  std::int64_t returned = 0;
  reader.read_features(q, [&](const db::FeatureRow& row) {
    if (returned) out += ',';
    append_feature_open(out, schema, row, projector);
    out += '}';
    ++returned;
    return out.size() < kMaxPageBytes;
  });
  tail(out, matched, returned);
  return geojson(std::move(out), *p.crs);
}

Response item_page(const Context& c, const Request& r, const Collection& col,
                   std::string_view fid_text) {
  const ServiceCrs* crs = &crs84();
  for (const auto& [k, v] : r.query) {
    if (k == "crs")
      crs = &crs_from_uri(v, "crs");
    else if (k != "f" && k != "token")
      throw ParamError("'" + k + "' is not a parameter of a feature; expected crs or f");
  }
  std::int64_t fid = 0;
  const auto parsed = std::from_chars(fid_text.data(), fid_text.data() + fid_text.size(), fid);
  const std::string collection = c.base_url + "/ogc/collections/" + std::string(col.id);
  const auto not_found = [&] {
    return problem(404, "Not Found",
                   "no feature '" + std::string(fid_text) + "' in " + collection + "/items");
  };
  if (parsed.ec != std::errc() || parsed.ptr != fid_text.data() + fid_text.size())
    return not_found();
  const auto row = c.store.features().feature(col.table, fid);
  if (!row) return not_found();

  const Projector projector(*crs);
  std::string out;
  append_feature_open(out, db::feature_schema(col.table), *row, projector);
  out += R"(,"links":[)";
  const std::string self = collection + "/items/" + std::to_string(fid);
  bool first = true;
  append_link(out, first, self + query_string(r.query), "self", kGeoJson, "This feature");
  append_link(out, first, self + query_string(with_f_json(r.query)), "alternate",
              "application/json", "This feature as JSON");
  append_link(out, first, collection, "collection", "application/json", "The collection");
  out += "]}";
  return geojson(std::move(out), *crs);
}

}  // namespace traverse::server::oapif
