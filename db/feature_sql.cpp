// Feature queries as SQL. Identifiers come only from the table's FeatureSchema (each request
// name is looked up there first); every value is a bound parameter.
#include "db/feature_sql.hpp"

#include <array>
#include <charconv>
#include <cmath>

#include "base/number.hpp"
#include "base/utc_time.hpp"
#include "db/iso_time.hpp"
#include "db/shape_intersects.hpp"

namespace traverse::db {

std::string quoted_name(std::string_view name) {
  return "\"" + std::string(name) + "\"";  // schema names only, none contains a quote
}

namespace {

using Arg = std::variant<std::int64_t, double, std::string>;
using Type = FeatureColumn::Type;

// Each level is a pair of parentheses: SQLite's parser stack (YYSTACKDEPTH 100) overflows near
// 32 nested ones ("parser stack overflow"), and a term adds two or three of its own.
constexpr int kMaxFilterDepth = 24;
constexpr std::size_t kIdsPerIn = 500;  // fid IN (…) lists are split into chunks this long
const FeatureColumn kFid{"fid", Type::integer, false, {}};

std::string_view type_name(Type t) {
  switch (t) {
    case Type::integer:
      return "integer";
    case Type::real:
      return "real";
    case Type::text:
      return "text";
    case Type::boolean:
      return "boolean";
    case Type::datetime:
      return "datetime";
  }
  return "text";
}

std::string shown(std::string_view s) {
  return "'" + std::string(s.substr(0, 80)) + (s.size() > 80 ? "…'" : "'");
}

std::string number_text(double v) {
  char buf[32];
  const auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, p) : std::to_string(v);
}

// --- the WHERE clause ---------------------------------------------------------------------

class SqlBuilder {
 public:
  explicit SqlBuilder(const FeatureSchema& schema) : schema_(schema) {}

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

  std::string order_by(const std::vector<SortKey>& keys) const {
    std::string s;
    bool has_fid = false;
    for (const auto& k : keys) {
      const auto& c = column(k.column, "sortBy");
      if (!s.empty()) s += ", ";
      s += quoted_name(c.name) + (k.descending ? " DESC" : "");
      if (c.name == "fid") {
        has_fid = true;
        break;  // unique: later keys change nothing
      }
    }
    if (!has_fid) s += std::string(s.empty() ? "" : ", ") + "\"fid\"";
    return s;
  }

  std::vector<Arg> args;

 private:
  const FeatureSchema& schema_;

  std::string table() const { return std::string(to_string(schema_.table)); }

  [[noreturn]] void fail(const std::string& what) const { throw QueryError(what); }

  const FeatureColumn& column(const std::string& name, std::string_view where) const {
    if (name == "fid") return kFid;
    for (const auto& c : schema_.columns)
      if (c.name == name) return c;
    std::string expected = "fid";
    for (const auto& c : schema_.columns) expected += ", " + c.name;
    if (name == schema_.geometry_column)
      fail(std::string(where) + ": the geometry '" + name + "' of " + table() +
           " is not a value property here (use bbox), expected one of " + expected);
    fail("unknown property " + shown(name) + " of " + table() + " (expected " + expected + ")");
  }

  // A value compared with column `c`, converted to what the column stores.
  Arg operand(const FeatureColumn& c, const FeatureValue& v, std::string_view what) const {
    const std::string where = what.empty() ? "" : std::string(what) + ": ";
    const std::string prop =
        "property '" + c.name + "' of " + table() + " is " + std::string(type_name(c.type));
    if (std::holds_alternative<std::monostate>(v))
      fail(where + "no value to compare '" + c.name + "' with (use is_null for NULL)");
    switch (c.type) {
      case Type::integer:
      case Type::real:
      case Type::boolean: {
        if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
        if (const auto* d = std::get_if<double>(&v)) {
          if (!std::isfinite(*d)) fail(where + prop + "; " + number_text(*d) + " is not finite");
          return *d;
        }
        const auto& s = std::get<std::string>(v);
        if (c.type == Type::boolean) {
          if (s == "true" || s == "1") return std::int64_t{1};
          if (s == "false" || s == "0") return std::int64_t{0};
          fail(where + prop + "; " + shown(s) + " is not true, false, 1 or 0");
        }
        if (const auto n = base::parse_finite(s)) {
          // An integral literal stays an integer, so integer columns compare exactly.
          if (const auto i = base::parse_int64(s)) return *i;
          return *n;
        }
        fail(where + prop + "; " + shown(s) + " is not a number");
      }
      case Type::text:
        if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
        if (const auto* d = std::get_if<double>(&v)) return number_text(*d);
        return std::get<std::string>(v);
      case Type::datetime: {
        if (const auto* i = std::get_if<std::int64_t>(&v)) return iso_utc(static_cast<double>(*i));
        if (const auto* d = std::get_if<double>(&v)) {
          if (!std::isfinite(*d)) fail(where + prop + "; " + number_text(*d) + " is not finite");
          return iso_utc(*d);
        }
        const auto& s = std::get<std::string>(v);
        const auto t = base::parse_iso8601_lenient(s);
        if (!t)
          fail(where + prop + "; " + shown(s) +
               " is not an ISO 8601 time (YYYY-MM-DD[Thh:mm[:ss[.sss]]][Z|±hh:mm])");
        return iso_utc(*t);  // the stored form, so that text order is time order
      }
    }
    fail(where + prop);
  }

  std::string param(Arg a) {
    args.push_back(std::move(a));
    return "?";
  }

  std::string condition(const Filter& f, int depth) {
    if (depth > kMaxFilterDepth)
      fail("filter nested deeper than " + std::to_string(kMaxFilterDepth) + " levels");
    switch (f.kind) {
      case Filter::Kind::all:
        return "1";
      case Filter::Kind::and_:
      case Filter::Kind::or_: {
        const bool is_and = f.kind == Filter::Kind::and_;
        if (f.children.empty())
          fail(std::string(is_and ? "and" : "or") + " needs at least one operand");
        std::string s = "(";
        for (std::size_t i = 0; i < f.children.size(); ++i) {
          if (i) s += is_and ? " AND " : " OR ";
          s += condition(f.children[i], depth + 1);
        }
        return s + ")";
      }
      case Filter::Kind::not_:
        if (f.children.size() != 1)
          fail("not needs exactly one operand, got " + std::to_string(f.children.size()));
        return "NOT (" + condition(f.children[0], depth + 1) + ")";
      case Filter::Kind::compare: {
        const auto& c = column(f.column, "compare");
        static constexpr const char* kOps[] = {"=", "<>", "<", "<=", ">", ">="};
        const auto op = static_cast<std::size_t>(f.op);
        if (op >= std::size(kOps)) fail("compare: unknown operator " + std::to_string(op));
        std::string s = quoted_name(c.name) + " " + kOps[op] + " " + param(operand(c, f.value, ""));
        if (c.type == Type::text && !f.match_case) s += " COLLATE NOCASE";
        return s;
      }
      case Filter::Kind::between: {
        const auto& c = column(f.column, "between");
        std::string s = quoted_name(c.name) + " BETWEEN ";
        s += param(operand(c, f.value, "between"));
        s += " AND " + param(operand(c, f.value2, "between"));
        return s;
      }
      case Filter::Kind::like:
        return like(f);
      case Filter::Kind::is_null:
        if (f.column == schema_.geometry_column)
          return quoted_name(schema_.geometry_column) + " IS NULL";
        return quoted_name(column(f.column, "is_null").name) + " IS NULL";
      case Filter::Kind::bbox: {
        // A line whose envelope overlaps the box may still pass beside it: lines are tested
        // exactly (points are exact already).
        if (schema_.geometry != GeometryKind::line_string_z || f.bbox[0] > f.bbox[2])
          return bbox(f.bbox);
        const auto& b = f.bbox;
        Shape box;
        box.parts = {{{b[0], b[1]}, {b[2], b[1]}, {b[2], b[3]}, {b[0], b[3]}}};
        return exactly(bbox(b), box);
      }
      case Filter::Kind::resource_id: {
        if (f.ids.empty()) return "0";
        std::string s = "(";
        for (std::size_t i = 0; i < f.ids.size(); ++i) {
          if (i % kIdsPerIn == 0)
            s += (i ? ") OR \"fid\" IN (" : "\"fid\" IN (");
          else
            s += ", ";
          s += param(f.ids[i]);
        }
        return s + "))";
      }
      case Filter::Kind::during:
        return during(f);
      case Filter::Kind::intersects: {
        // The R-tree and the envelopes narrow the rows to the shape's box; the exact test
        // runs on those only.
        return exactly(bbox(shape_envelope(f.shape)), f.shape);
      }
    }
    fail("unknown filter kind " + std::to_string(static_cast<int>(f.kind)));
  }

  // '*' any run, '?' one character, '\' makes the next one literal. Case-sensitive patterns
  // become GLOB (SQLite's LIKE ignores ASCII case), the others LIKE … ESCAPE '\'.
  std::string like(const Filter& f) {
    const auto& c = column(f.column, "like");
    if (c.type != Type::text && c.type != Type::datetime)
      fail("like: property '" + c.name + "' of " + table() + " is " +
           std::string(type_name(c.type)) + ", like needs a text property");
    const auto* pattern = std::get_if<std::string>(&f.value);
    if (!pattern) fail("like: the pattern for '" + c.name + "' must be a string");
    std::string out;
    for (std::size_t i = 0; i < pattern->size(); ++i) {
      char ch = (*pattern)[i];
      bool literal = false;
      if (ch == '\\') {
        if (i + 1 == pattern->size()) fail("like: pattern " + shown(*pattern) + " ends in '\\'");
        ch = (*pattern)[++i];
        literal = true;
      }
      if (f.match_case) {
        if (!literal && ch == '*')
          out += '*';
        else if (!literal && ch == '?')
          out += '?';
        else if (ch == '*' || ch == '?' || ch == '[')
          out += std::string("[") + ch + "]";
        else
          out += ch;
      } else {
        if (!literal && ch == '*')
          out += '%';
        else if (!literal && ch == '?')
          out += '_';
        else if (ch == '%' || ch == '_' || ch == '\\')
          out += std::string("\\") + ch;
        else
          out += ch;
      }
    }
    if (f.match_case) return quoted_name(c.name) + " GLOB " + param(out);
    return quoted_name(c.name) + " LIKE " + param(out) + " ESCAPE '\\'";
  }

  // The R-tree narrows the candidates; the envelope in each blob's header then decides exactly
  // (the R-tree keeps 32-bit floats rounded outwards, so it may hold a few rows just outside).
  std::string bbox(const std::array<double, 4>& b) {
    for (const double v : b)
      if (!std::isfinite(v)) fail("bbox: coordinates must be finite numbers");
    if (b[1] > b[3])
      fail("bbox: min_lat " + number_text(b[1]) + " is above max_lat " + number_text(b[3]));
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

  std::string during(const Filter& f) {
    if (schema_.time_column.empty())
      fail("during: " + table() + " has no time column (filter on t instead)");
    const std::string c = quoted_name(schema_.time_column);
    for (const auto& v : {f.from_unix, f.to_unix})
      if (v && !std::isfinite(*v)) fail("during: times must be finite Unix seconds");
    if (f.from_unix && f.to_unix && *f.from_unix > *f.to_unix)
      fail("during: the start " + iso_utc(*f.from_unix) + " is after the end " +
           iso_utc(*f.to_unix));
    std::string s = c + " IS NOT NULL";
    if (f.from_unix) s += " AND " + c + " >= " + param(iso_utc(*f.from_unix));
    if (f.to_unix) s += " AND " + c + " <= " + param(iso_utc(*f.to_unix));
    return "(" + s + ")";
  }
};

void check_paging(const FeatureQuery& q) {
  if (q.start_index < 0)
    throw QueryError("startIndex must be 0 or more, got " + std::to_string(q.start_index));
  if (q.count < -1)
    throw QueryError("count must be 0 or more (or -1 for all), got " + std::to_string(q.count));
}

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
