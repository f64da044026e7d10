// Feature queries as the GeoPackage's SQL (SQLite with the GeoPackage functions); the filter's
// walk and checks are feature_sql_writer.cpp's.
#include "db/feature_sql.hpp"

#include <array>

#include "db/shape_intersects.hpp"

namespace traverse::db {

namespace {

constexpr std::size_t kIdsPerIn = 500;  // fid IN (…) lists are split into chunks this long

// --- the WHERE clause ---------------------------------------------------------------------

class SqlBuilder final : public FeatureSqlWriter {
 public:
  using FeatureSqlWriter::FeatureSqlWriter;

  // `session_as_fid_list`: the session's rows as a list of fids (from the covering index
  // steps_session etc.), which a query in fid order then walks in order and stops early, where
  // `session_id = ?` would fetch and sort every row of the session first.
  std::string where(const FeatureQuery& q, bool session_as_fid_list = false) {
    std::string w = condition(q.filter, 0);
    if (!q.session_id.empty()) {
      if (session_as_fid_list)
        w = "(" + w + ") AND \"fid\" IN (SELECT \"fid\" FROM " + quoted_name(table()) +
            " WHERE \"session_id\" = ?)";
      else
        w = "(" + w + ") AND \"session_id\" = ?";
      args.emplace_back(q.session_id);
    }
    return w;
  }

 private:
  std::string param(SqlArg a) override {
    args.push_back(std::move(a));
    return "?";
  }

  std::string constant(bool v) override { return v ? "1" : "0"; }

  std::string compare(const FeatureColumn& c, std::string_view op, SqlArg v,
                      bool match_case) override {
    std::string s = quoted_name(c.name) + " " + std::string(op) + " " + param(std::move(v));
    if (c.type == FeatureColumn::Type::text && !match_case) s += " COLLATE NOCASE";
    return s;
  }

  std::string between(const FeatureColumn& c, SqlArg low, SqlArg high) override {
    std::string s = quoted_name(c.name) + " BETWEEN ";
    s += param(std::move(low));
    s += " AND " + param(std::move(high));
    return s;
  }

  // Case-sensitive patterns become GLOB (SQLite's LIKE ignores ASCII case), the others
  // LIKE … ESCAPE '\'.
  std::string like(const FeatureColumn& c, const std::vector<LikeChar>& pattern,
                   bool match_case) override {
    if (!match_case)
      return quoted_name(c.name) + " LIKE " + param(like_pattern(pattern)) + " ESCAPE '\\'";
    std::string out;
    for (const auto& [kind, ch] : pattern) {
      if (kind == LikeChar::Kind::any_run)
        out += '*';
      else if (kind == LikeChar::Kind::one)
        out += '?';
      else if (ch == '*' || ch == '?' || ch == '[')
        out += std::string("[") + ch + "]";
      else
        out += ch;
    }
    return quoted_name(c.name) + " GLOB " + param(out);
  }

  std::string bbox(const std::array<double, 4>& b) override {
    // A line whose envelope overlaps the box may still pass beside it: lines are tested
    // exactly (points are exact already).
    if (schema_.geometry != GeometryKind::line_string_z || b[0] > b[2]) return rtree_bbox(b);
    Shape box;
    box.parts = {{{b[0], b[1]}, {b[2], b[1]}, {b[2], b[3]}, {b[0], b[3]}}};
    return exactly(rtree_bbox(b), box);
  }

  std::string ids(const std::vector<std::int64_t>& fids) override {
    std::string s = "(";
    for (std::size_t i = 0; i < fids.size(); ++i) {
      if (i % kIdsPerIn == 0)
        s += (i ? ") OR \"fid\" IN (" : "\"fid\" IN (");
      else
        s += ", ";
      s += param(fids[i]);
    }
    return s + "))";
  }

  // The R-tree and the envelopes narrow the rows to the shape's box; the exact test runs on
  // those only.
  std::string intersects(const Shape& shape, const std::array<double, 4>& envelope) override {
    return exactly(rtree_bbox(envelope), shape);
  }

  std::string sort_key(const FeatureColumn& c, bool descending) override {
    return quoted_name(c.name) + (descending ? " DESC" : "");
  }

  // The R-tree narrows the candidates; the envelope in each blob's header then decides exactly
  // (the R-tree keeps 32-bit floats rounded outwards, so it may hold a few rows just outside).
  std::string rtree_bbox(const std::array<double, 4>& b) {
    check_box(b);
    const std::string rtree = quoted_name("rtree_" + table() + "_geom");
    const std::string g = quoted_name(schema_.geometry_column);
    // One parameter per statement: the operands of a chain of + are not evaluated in order.
    auto range = [&](double min_lon, double max_lon) {
      std::string s = "(\"fid\" IN (SELECT id FROM " + rtree + " WHERE maxx >= ";
      s += param(min_lon);
      s += " AND minx <= " + param(max_lon);
      s += " AND maxy >= " + param(b[1]);
      s += " AND miny <= " + param(b[3]);
      s += ") AND ST_MaxX(" + g + ") >= " + param(min_lon);
      s += " AND ST_MinX(" + g + ") <= " + param(max_lon);
      s += " AND ST_MaxY(" + g + ") >= " + param(b[1]);
      s += " AND ST_MinY(" + g + ") <= " + param(b[3]);
      return s + ")";
    };
    if (b[0] <= b[2]) return range(b[0], b[2]);
    // Across the antimeridian: two boxes.
    return "(" + range(b[0], 180.0) + " OR " + range(-180.0, b[2]) + ")";
  }

  // Rows `narrowed` (by the R-tree) whose geometry meets the shape. Parameters are numbered in
  // the order they are added: the narrowing's first.
  std::string exactly(std::string narrowed, const Shape& shape) {
    std::string s = "(" + std::move(narrowed);
    s += " AND traverse_intersects(" + quoted_name(schema_.geometry_column) + ", ";
    s += param(encode_shape(shape));
    return s + "))";
  }

  std::string during(const std::optional<std::string>& from,
                     const std::optional<std::string>& to) override {
    const std::string c = quoted_name(schema_.time_column);
    std::string s = c + " IS NOT NULL";
    if (from) s += " AND " + c + " >= " + param(*from);
    if (to) s += " AND " + c + " <= " + param(*to);
    return "(" + s + ")";
  }
};

std::string select_list(const FeatureSchema& s) {
  std::string cols = "\"fid\"";
  for (const auto& c : s.columns) cols += ", " + quoted_name(c.name);
  return cols + ", " + quoted_name(s.geometry_column);
}

}  // namespace

FeatureSql feature_select_sql(const FeatureQuery& q) {
  check_paging(q);
  const auto& s = feature_schema(q.table);
  const bool fid_order =
      q.sort.empty() || (q.sort.front().column == "fid" && !q.sort.front().descending);
  SqlBuilder b(s);
  const std::string table = quoted_name(to_string(q.table));
  const std::string where = b.where(q, fid_order);
  const std::string order = b.order_by(q.sort);
  FeatureSql out;
  out.args = std::move(b.args);
  out.sql = "SELECT " + select_list(s) + " FROM " + table + " WHERE " + where + " ORDER BY " +
            order + " LIMIT ? OFFSET ?";
  out.args.emplace_back(q.count < 0 ? std::int64_t{-1} : q.count);
  // A plain OFFSET: the default order walks the rowid b-tree and skipped rows are not decoded.
  // Skipping in a fid-only subquery first measured no faster (feature_query_bench, mmap on).
  out.args.emplace_back(q.start_index);
  return out;
}

FeatureSql feature_count_sql(const FeatureQuery& q) {
  const auto& s = feature_schema(q.table);
  SqlBuilder b(s);
  FeatureSql out;
  out.sql = "SELECT count(*) FROM " + quoted_name(to_string(q.table)) + " WHERE " + b.where(q);
  out.args = std::move(b.args);
  return out;
}

}  // namespace traverse::db
