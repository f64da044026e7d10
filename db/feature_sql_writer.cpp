// The dialect-independent part of the feature SQL: identifiers come only from the table's
// FeatureSchema (each request name is looked up there first); every value is a bound parameter.
#include "db/feature_sql_writer.hpp"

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

using Type = FeatureColumn::Type;

// Each level is a pair of parentheses: SQLite's parser stack (YYSTACKDEPTH 100) overflows near
// 32 nested ones ("parser stack overflow"), and a term adds two or three of its own.
// PostgreSQL's limit is far deeper; one limit keeps the backends' answers the same.
constexpr int kMaxFilterDepth = 24;
const FeatureColumn kFid{"fid", Type::integer, false, {}};

std::string shown(std::string_view s) {
  return "'" + std::string(s.substr(0, 80)) + (s.size() > 80 ? "…'" : "'");
}

}  // namespace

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

std::string number_text(double v) {
  char buf[32];
  const auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, p) : std::to_string(v);
}

void check_paging(const FeatureQuery& q) {
  if (q.start_index < 0)
    throw QueryError("startIndex must be 0 or more, got " + std::to_string(q.start_index));
  if (q.count < -1)
    throw QueryError("count must be 0 or more (or -1 for all), got " + std::to_string(q.count));
}

std::string like_pattern(const std::vector<LikeChar>& pattern) {
  std::string out;
  for (const auto& [kind, ch] : pattern) {
    if (kind == LikeChar::Kind::any_run)
      out += '%';
    else if (kind == LikeChar::Kind::one)
      out += '_';
    else if (ch == '%' || ch == '_' || ch == '\\')
      out += std::string("\\") + ch;
    else
      out += ch;
  }
  return out;
}

void FeatureSqlWriter::fail(const std::string& what) const {
  throw QueryError(what);
}

const FeatureColumn& FeatureSqlWriter::column(const std::string& name,
                                              std::string_view where) const {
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

SqlArg FeatureSqlWriter::operand(const FeatureColumn& c, const FeatureValue& v,
                                 std::string_view what) const {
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

void FeatureSqlWriter::check_box(const std::array<double, 4>& b) const {
  for (const double v : b)
    if (!std::isfinite(v)) fail("bbox: coordinates must be finite numbers");
  if (b[1] > b[3])
    fail("bbox: min_lat " + number_text(b[1]) + " is above max_lat " + number_text(b[3]));
}

// A FES/CQL pattern ('*' any run, '?' one character, '\\' makes the next one literal) as the
// characters each dialect writes its own way.
std::vector<LikeChar> FeatureSqlWriter::like_chars(const FeatureColumn& c,
                                                   const FeatureValue& value) const {
  const auto* pattern = std::get_if<std::string>(&value);
  if (!pattern) fail("like: the pattern for '" + c.name + "' must be a string");
  std::vector<LikeChar> chars;
  for (std::size_t i = 0; i < pattern->size(); ++i) {
    const char ch = (*pattern)[i];
    if (ch == '\\') {
      if (i + 1 == pattern->size()) fail("like: pattern " + shown(*pattern) + " ends in '\\'");
      chars.push_back({LikeChar::Kind::literal, (*pattern)[++i]});
    } else if (ch == '*') {
      chars.push_back({LikeChar::Kind::any_run, ch});
    } else if (ch == '?') {
      chars.push_back({LikeChar::Kind::one, ch});
    } else {
      chars.push_back({LikeChar::Kind::literal, ch});
    }
  }
  return chars;
}

std::string FeatureSqlWriter::condition(const Filter& f, int depth) {
  if (depth > kMaxFilterDepth)
    fail("filter nested deeper than " + std::to_string(kMaxFilterDepth) + " levels");
  switch (f.kind) {
    case Filter::Kind::all:
      return constant(true);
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
      return compare(c, kOps[op], operand(c, f.value, ""), f.match_case);
    }
    case Filter::Kind::between: {
      const auto& c = column(f.column, "between");
      auto low = operand(c, f.value, "between");
      return between(c, std::move(low), operand(c, f.value2, "between"));
    }
    case Filter::Kind::like: {
      const auto& c = column(f.column, "like");
      if (c.type != Type::text && c.type != Type::datetime)
        fail("like: property '" + c.name + "' of " + table() + " is " +
             std::string(type_name(c.type)) + ", like needs a text property");
      return like(c, like_chars(c, f.value), f.match_case);
    }
    case Filter::Kind::is_null:
      if (f.column == schema_.geometry_column)
        return quoted_name(schema_.geometry_column) + " IS NULL";
      return quoted_name(column(f.column, "is_null").name) + " IS NULL";
    case Filter::Kind::bbox:
      check_box(f.bbox);
      return bbox(f.bbox);
    case Filter::Kind::resource_id:
      if (f.ids.empty()) return constant(false);
      return ids(f.ids);
    case Filter::Kind::during: {
      if (schema_.time_column.empty())
        fail("during: " + table() + " has no time column (filter on t instead)");
      for (const auto& v : {f.from_unix, f.to_unix})
        if (v && !std::isfinite(*v)) fail("during: times must be finite Unix seconds");
      if (f.from_unix && f.to_unix && *f.from_unix > *f.to_unix)
        fail("during: the start " + iso_utc(*f.from_unix) + " is after the end " +
             iso_utc(*f.to_unix));
      auto iso = [](const std::optional<double>& t) {
        return t ? std::optional<std::string>(iso_utc(*t)) : std::nullopt;
      };
      return during(iso(f.from_unix), iso(f.to_unix));
    }
    case Filter::Kind::intersects:
      return intersects(f.shape, shape_envelope(f.shape));
  }
  fail("unknown filter kind " + std::to_string(static_cast<int>(f.kind)));
}

std::string FeatureSqlWriter::order_by(const std::vector<SortKey>& keys) {
  std::string s;
  bool has_fid = false;
  for (const auto& k : keys) {
    const auto& c = column(k.column, "sortBy");
    if (!s.empty()) s += ", ";
    s += sort_key(c, k.descending);
    if (c.name == "fid") {
      has_fid = true;
      break;  // unique: later keys change nothing
    }
  }
  if (!has_fid) s += std::string(s.empty() ? "" : ", ") + sort_key(kFid, false);
  return s;
}

}  // namespace traverse::db
