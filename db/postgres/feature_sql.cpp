// Feature queries as PostgreSQL/PostGIS SQL; the filter's walk and checks are
// feature_sql_writer.cpp's, shared with the GeoPackage, so both refuse the same queries alike.
#include "db/postgres/feature_sql.hpp"

#include <algorithm>

namespace traverse::db::pg {
namespace {

using Type = FeatureColumn::Type;

// A geometry literal for ST_GeomFromEWKT-style input: "SRID=4326;" then WKT, each number in its
// shortest exact form (PostGIS reads it back with strtod: the same double).
class Wkt {
 public:
  explicit Wkt(std::string_view type) : s_("SRID=4326;" + std::string(type) + "(") {}
  void ring(const std::vector<std::array<double, 2>>& part, bool close) {
    open_part();
    for (std::size_t i = 0; i < part.size(); ++i) point(part[i], i > 0);
    if (close && part.size() > 1 && part.front() != part.back()) point(part.front(), true);
    s_ += ')';
  }
  void lone(const std::array<double, 2>& p) {  // a MULTIPOINT's member
    open_part();
    point(p, false);
    s_ += ')';
  }
  std::string done() { return s_ + ")"; }

 private:
  void open_part() {
    if (parts_++) s_ += ',';
    s_ += '(';
  }
  void point(const std::array<double, 2>& p, bool comma) {
    if (comma) s_ += ',';
    s_ += number_text(p[0]) + " " + number_text(p[1]);
  }
  std::string s_;
  int parts_ = 0;
};

class PgSqlBuilder final : public FeatureSqlWriter {
 public:
  using FeatureSqlWriter::FeatureSqlWriter;

  // Whether the filter narrows the rows by a box the GiST index serves (schema.cpp, version 2).
  static bool boxed(const Filter& f) {
    if (f.kind == Filter::Kind::bbox) return f.bbox[0] <= f.bbox[2];
    if (f.kind == Filter::Kind::intersects) return true;
    if (f.kind == Filter::Kind::and_)
      return std::any_of(f.children.begin(), f.children.end(), boxed);
    return false;
  }

  std::string where(const FeatureQuery& q) {
    std::string w = condition(q.filter, 0);
    if (!q.session_id.empty()) w = "(" + w + ") AND \"session_id\" = " + param(q.session_id);
    return w;
  }

 private:
  std::string param(SqlArg a) override {
    args.push_back(std::move(a));
    return "$" + std::to_string(args.size());
  }

  // A value for column `c` with its type, so that PostgreSQL neither guesses it from the column
  // (an integer column against 2.5) nor refuses a mix.
  std::string typed(const FeatureColumn& c, SqlArg v) {
    const char* cast = c.type == Type::text                      ? "::text"
                       : c.type == Type::datetime                ? "::timestamptz"
                       : std::holds_alternative<std::int64_t>(v) ? "::bigint"
                                                                 : "::float8";
    return param(std::move(v)) + cast;
  }

  // The column as the GeoPackage compares it: booleans as 0/1, text bytewise when ordered.
  std::string value(const FeatureColumn& c, bool ordered) const {
    if (c.type == Type::boolean) return quoted_name(c.name) + "::integer";
    if (c.type == Type::text && ordered) return quoted_name(c.name) + " COLLATE \"C\"";
    return quoted_name(c.name);
  }

  std::string constant(bool v) override { return v ? "true" : "false"; }

  std::string compare(const FeatureColumn& c, std::string_view op, SqlArg v,
                      bool match_case) override {
    const std::string o(op);
    if (c.type == Type::text && !match_case)  // NOCASE: ASCII letters only, as in C's lower()
      return "lower(" + value(c, true) + ") " + o + " lower(" + typed(c, std::move(v)) +
             " COLLATE \"C\")";
    // Equality needs no collation: the indexes on session_id etc. then serve it.
    return value(c, o != "=" && o != "<>") + " " + o + " " + typed(c, std::move(v));
  }

  std::string between(const FeatureColumn& c, SqlArg low, SqlArg high) override {
    std::string s = value(c, true) + " BETWEEN " + typed(c, std::move(low));
    return s + " AND " + typed(c, std::move(high));
  }

  std::string like(const FeatureColumn& c, const std::vector<LikeChar>& pattern,
                   bool match_case) override {
    const std::string text = c.type == Type::datetime ? "traverse_iso(" + quoted_name(c.name) + ")"
                                                      : quoted_name(c.name);
    const std::string p = param(like_pattern(pattern)) + "::text";
    if (match_case) return text + " LIKE " + p + " ESCAPE '\\'";
    return "lower(" + text + " COLLATE \"C\") LIKE lower(" + p + " COLLATE \"C\") ESCAPE '\\'";
  }

  // Exact, touching counts: ST_Intersects with the box (for points and lines alike, in double
  // precision). Its support function gives the GiST index its condition, `geom && box`, with
  // the estimate of the rows in the box. Written out as well, `geom &&` would count twice in
  // the estimate (a few rows for 100,000), and the planner would then collect and sort the box's
  // rows rather than read the first page of them in fid order from the index.
  std::string bbox(const std::array<double, 4>& b) override {
    const std::string g = quoted_name(schema_.geometry_column);
    if (b[0] <= b[2]) return "ST_Intersects(" + g + ", " + envelope(b[0], b[1], b[2], b[3]) + ")";
    // Across the antimeridian: two boxes; lines by their envelope there, as in the GeoPackage.
    auto range = [&](double min_lon, double max_lon) {
      if (schema_.geometry != GeometryKind::line_string_z)
        return "ST_Intersects(" + g + ", " + envelope(min_lon, b[1], max_lon, b[3]) + ")";
      std::string s = "(" + g + " && " + envelope(min_lon, b[1], max_lon, b[3]);
      s += " AND ST_XMax(" + g + ") >= " + param(min_lon) + "::float8";
      s += " AND ST_XMin(" + g + ") <= " + param(max_lon) + "::float8";
      s += " AND ST_YMax(" + g + ") >= " + param(b[1]) + "::float8";
      return s + " AND ST_YMin(" + g + ") <= " + param(b[3]) + "::float8)";
    };
    return "(" + range(b[0], 180.0) + " OR " + range(-180.0, b[2]) + ")";
  }

  // The box as a geometry; a box without width or height is a line or a point (ST_MakeEnvelope
  // would make an empty polygon of it, which meets nothing).
  std::string envelope(double min_lon, double min_lat, double max_lon, double max_lat) {
    const std::string x0 = param(min_lon) + "::float8", y0 = param(min_lat) + "::float8";
    if (min_lon == max_lon && min_lat == max_lat)
      return "ST_SetSRID(ST_MakePoint(" + x0 + ", " + y0 + "), 4326)";
    const std::string x1 = param(max_lon) + "::float8", y1 = param(max_lat) + "::float8";
    if (min_lon == max_lon || min_lat == max_lat)
      return "ST_SetSRID(ST_MakeLine(ST_MakePoint(" + x0 + ", " + y0 + "), ST_MakePoint(" + x1 +
             ", " + y1 + ")), 4326)";
    return "ST_MakeEnvelope(" + x0 + ", " + y0 + ", " + x1 + ", " + y1 + ", 4326)";
  }

  std::string ids(const std::vector<std::int64_t>& fids) override {
    std::string list = "{";
    for (std::size_t i = 0; i < fids.size(); ++i) list += (i ? "," : "") + std::to_string(fids[i]);
    return "\"fid\" = ANY(" + param(list + "}") + "::bigint[])";
  }

  std::string during(const std::optional<std::string>& from,
                     const std::optional<std::string>& to) override {
    const std::string c = quoted_name(schema_.time_column);
    std::string s = c + " IS NOT NULL";
    if (from) s += " AND " + c + " >= " + param(*from) + "::timestamptz";
    if (to) s += " AND " + c + " <= " + param(*to) + "::timestamptz";
    return "(" + s + ")";
  }

  // shape_intersects.hpp's meaning in PostGIS (planar, touching counts). Points and lines: they
  // meet the geometry. Polygons: `parts` are rings under the even-odd rule, with no telling
  // which is a hole of which, so no one PostGIS polygon says it; instead the geometry meets the
  // rings' edges, or (meeting none, it lies in one face of them) its first position is inside
  // an odd number of rings.
  std::string intersects(const Shape& shape, const std::array<double, 4>& e) override {
    const std::string g = quoted_name(schema_.geometry_column);
    std::string s = "(" + g + " && " + envelope(e[0], e[1], e[2], e[3]) + " AND ";
    if (shape.type == Shape::Type::point) {
      Wkt points("MULTIPOINT");
      for (const auto& part : shape.parts)
        for (const auto& p : part) points.lone(p);
      return s + "ST_Intersects(" + g + ", " + param(points.done()) + "::geometry))";
    }
    const bool polygon = shape.type == Shape::Type::polygon;
    Wkt edges("MULTILINESTRING");
    for (const auto& part : shape.parts) edges.ring(part, polygon);
    s += "(ST_Intersects(" + g + ", " + param(edges.done()) + "::geometry)";
    if (!polygon) return s + "))";
    std::string rings = "{";
    for (const auto& part : shape.parts) {
      Wkt ring("POLYGON");
      ring.ring(part, true);
      rings += (rings.size() > 1 ? ":\"" : "\"") + ring.done() + "\"";  // geometry[]: ':'-separated
    }
    const std::string first =
        schema_.geometry == GeometryKind::line_string_z ? "ST_StartPoint(" + g + ")" : g;
    return s + " OR (SELECT count(*) FROM unnest(" + param(rings + "}") +
           "::geometry[]) AS r (ring) WHERE ST_Intersects(r.ring, " + first + ")) % 2 = 1))";
  }

  // SQLite's order: text bytewise, NULLs first ascending and last descending.
  std::string sort_key(const FeatureColumn& c, bool descending) override {
    std::string s = quoted_name(c.name) + (c.type == Type::text ? " COLLATE \"C\"" : "");
    if (descending) s += " DESC";
    if (c.nullable) s += descending ? " NULLS LAST" : " NULLS FIRST";
    return s;
  }
};

std::string select_list(const FeatureSchema& s) {
  std::string cols = "\"fid\"";
  for (const auto& c : s.columns) {
    const std::string name = quoted_name(c.name);
    if (c.type == Type::datetime)
      cols += ", traverse_iso(" + name + ")";
    else if (c.type == Type::boolean)
      cols += ", " + name + "::integer";
    else
      cols += ", " + name;
  }
  return cols + ", ST_AsBinary(" + quoted_name(s.geometry_column) + ")";
}

}  // namespace

FeatureSql feature_select_sql(const FeatureQuery& q) {
  check_paging(q);
  const auto& s = feature_schema(q.table);
  PgSqlBuilder b(s);
  const std::string where = b.where(q);
  std::string order = b.order_by(q.sort);
  // A box's page in fid order: nearest to 0 first is fid order (fids are positive), and the
  // (geom, fid) index reads it so, stopping after the page.
  if (order == "\"fid\"" && PgSqlBuilder::boxed(q.filter)) order = "\"fid\" <-> 0::bigint";
  FeatureSql out;
  out.args = std::move(b.args);
  out.sql = "SELECT " + select_list(s) + " FROM " + quoted_name(to_string(q.table)) + " WHERE " +
            where + " ORDER BY " + order;
  if (q.count >= 0) {
    out.args.emplace_back(q.count);
    out.sql += " LIMIT $" + std::to_string(out.args.size()) + "::bigint";
  }
  out.args.emplace_back(q.start_index);
  out.sql += " OFFSET $" + std::to_string(out.args.size()) + "::bigint";
  return out;
}

FeatureSql feature_count_sql(const FeatureQuery& q) {
  PgSqlBuilder b(feature_schema(q.table));
  FeatureSql out;
  out.sql = "SELECT count(*) FROM " + quoted_name(to_string(q.table)) + " WHERE " + b.where(q);
  out.args = std::move(b.args);
  return out;
}

}  // namespace traverse::db::pg
