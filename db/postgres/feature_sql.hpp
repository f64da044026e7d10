#pragma once
// A FeatureQuery as the PostgreSQL SELECT it runs as: one statement with $1… parameters over the
// PostGIS layer (schema.cpp), bbox through its GiST index. The rows and their order are the
// GeoPackage's (db/feature_sql.cpp): text compares and sorts bytewise (COLLATE "C", ASCII case
// folding as SQLite's NOCASE), NULLs sort first, times compare as the instants they are.
// Selected: fid, the schema's columns (datetime as traverse_iso's text, boolean as 0/1), then
// the geometry as WKB.
#include "db/feature_sql_writer.hpp"

namespace traverse::db::pg {

// Both throw QueryError for a query that cannot be asked, with the GeoPackage's messages.
FeatureSql feature_select_sql(const FeatureQuery& q);
FeatureSql feature_count_sql(const FeatureQuery& q);

}  // namespace traverse::db::pg
