#pragma once
// A FeatureQuery as the SQL it runs as: one parameterised SELECT over the feature table, with
// bbox going through the table's GeoPackage R-tree. For the reader, the tests and EXPLAIN in
// the benchmark.
#include "db/feature_reader.hpp"
#include "db/feature_sql_writer.hpp"

namespace traverse::db {

// Both throw QueryError for a query that cannot be asked (an unknown property, a bad value).
FeatureSql feature_select_sql(const FeatureQuery& q);
FeatureSql feature_count_sql(const FeatureQuery& q);

}  // namespace traverse::db
