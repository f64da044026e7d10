#pragma once
// What every backend's feature SQL shares: the walk over a FeatureQuery's filter with its checks
// (the columns it names, its values converted to what each column stores, the limits), each
// with the message the services answer 400 with. A dialect (feature_sql.cpp for the
// GeoPackage, postgres/feature_sql.cpp for PostGIS) writes each term; so both backends refuse
// the same queries with the same words.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "db/feature_query.hpp"

namespace traverse::db {

using SqlArg = std::variant<std::int64_t, double, std::string>;

struct FeatureSql {
  std::string sql;
  std::vector<SqlArg> args;
};

// A table or column name of the schema as an SQL identifier.
std::string quoted_name(std::string_view name);

std::string_view type_name(FeatureColumn::Type t);  // "integer", …
std::string number_text(double v);                  // shortest exact form

// Throws QueryError for a negative start_index or a count below -1.
void check_paging(const FeatureQuery& q);

// One character of a like pattern ('*' any run, '?' one character, '\' escapes the next one).
struct LikeChar {
  enum class Kind { literal, any_run, one } kind = Kind::literal;
  char c = 0;  // for literal
};

// The pattern in SQL LIKE syntax: '%', '_', and '\' escaping a literal '%', '_' or '\'
// (for LIKE … ESCAPE '\').
std::string like_pattern(const std::vector<LikeChar>& pattern);

class FeatureSqlWriter {
 public:
  explicit FeatureSqlWriter(const FeatureSchema& schema) : schema_(schema) {}
  virtual ~FeatureSqlWriter() = default;

  // The filter as an SQL condition; its values are appended to `args` as they are written.
  std::string condition(const Filter& f, int depth = 0);
  // The sort keys, completed by fid ascending (unique: later keys change nothing).
  std::string order_by(const std::vector<SortKey>& keys);

  std::vector<SqlArg> args;

 protected:
  const FeatureSchema& schema_;
  // A like filter's pattern ('*' any run, '?' one character, '\\' escapes), checked.
  std::vector<LikeChar> like_chars(const FeatureColumn& c, const FeatureValue& value) const;

  std::string table() const { return std::string(to_string(schema_.table)); }
  [[noreturn]] void fail(const std::string& what) const;
  const FeatureColumn& column(const std::string& name, std::string_view where) const;
  // A value compared with column `c`, converted to what the column stores.
  SqlArg operand(const FeatureColumn& c, const FeatureValue& v, std::string_view what) const;

  // The dialect. `op` is one of = <> < <= > >=; boxes and times are checked already.
  virtual std::string param(SqlArg a) = 0;  // appends to args, returns its placeholder
  virtual std::string constant(bool v) = 0;
  virtual std::string compare(const FeatureColumn& c, std::string_view op, SqlArg v,
                              bool match_case) = 0;
  virtual std::string between(const FeatureColumn& c, SqlArg low, SqlArg high) = 0;
  virtual std::string like(const FeatureColumn& c, const std::vector<LikeChar>& pattern,
                           bool match_case) = 0;
  virtual std::string bbox(const std::array<double, 4>& box) = 0;
  virtual std::string ids(const std::vector<std::int64_t>& fids) = 0;  // not empty
  // The time column within [from, to] (ISO 8601 as the GeoPackage stores it; either may be open).
  virtual std::string during(const std::optional<std::string>& from,
                             const std::optional<std::string>& to) = 0;
  virtual std::string intersects(const Shape& shape, const std::array<double, 4>& envelope) = 0;
  virtual std::string sort_key(const FeatureColumn& c, bool descending) = 0;

  // bbox's checks: finite coordinates, min_lat not above max_lat.
  void check_box(const std::array<double, 4>& b) const;
};

}  // namespace traverse::db
