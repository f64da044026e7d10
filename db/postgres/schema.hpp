#pragma once
// The PostgreSQL store's schema, in versioned migrations like the GeoPackage's (migrations.hpp):
// the same tables and columns, the feature tables as PostGIS layers in EPSG:4326 with GiST
// indexes, so that QGIS or `ogrinfo PG:…` open them directly.
#include <string>
#include <vector>

#include "db/postgres/connection.hpp"

namespace traverse::db::pg {

const std::vector<std::string>& schema_migrations();  // [0] makes version 1, …
int schema_version(Connection& c);                    // 0 for an empty database
// Brings the database to the newest version, one transaction per step, under an advisory lock
// (instances starting together migrate once). Throws StoreError for a schema newer than this
// program knows, or a database without PostGIS that the connecting role may not add it to.
int apply_migrations(Connection& c);

// Every write transaction bumps the store's generation last (FeatureReader::generation()): a
// reader that sees the new number sees the commit, on any instance.
void bump_generation(Connection& c);
std::uint64_t read_generation(Connection& c);

}  // namespace traverse::db::pg
