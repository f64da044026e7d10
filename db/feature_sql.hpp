#pragma once
// A FeatureQuery as the SQL it runs as: one parameterised SELECT over the feature table, with
// bbox going through the table's GeoPackage R-tree. For the reader, the tests and EXPLAIN in
// the benchmark.
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "db/feature_reader.hpp"

namespace traverse::db {

struct FeatureSql {
  std::string sql;
  std::vector<std::variant<std::int64_t, double, std::string>> args;
};
// Both throw QueryError for a query that cannot be asked (an unknown property, a bad value).
FeatureSql feature_select_sql(const FeatureQuery& q);
FeatureSql feature_count_sql(const FeatureQuery& q);

// A table or column name of the schema as an SQL identifier.
std::string quoted_name(std::string_view name);

}  // namespace traverse::db
