#pragma once
// What `traverse migrate` moves: every table both stores share, column by column, with how each
// column's values travel (GeoPackage ISO text to timestamptz, 0/1 to boolean, GeoPackage geometry
// blobs to PostGIS geometries). The copy and the check read the same list, so a column the copy
// moves is a column the check compares. Parents come before the tables that refer to them.
#include <string>
#include <string_view>
#include <vector>

namespace traverse::db {

struct MigratedColumn {
  enum class Kind {
    text,
    integer,
    real,
    boolean,
    time,      // DATETIME text in the GeoPackage, timestamptz in PostgreSQL
    geometry,  // GeoPackage binary, PostGIS geometry in EPSG:4326
    document,  // text compared by SHA-256 (large JSON documents)
  };
  std::string_view name;
  Kind kind = Kind::text;
};

struct MigratedTable {
  std::string_view name;
  std::vector<MigratedColumn> columns;  // the first is the key the rows are ordered by
  bool features = false;                // a feature table: its extents are kept per session
  bool identity = true;                 // the key is an identity column (its sequence is set)
};

const std::vector<MigratedTable>& migrated_tables();

// "\"index\", t, …": the column list quoted for SQL (both dialects quote with ").
std::string column_list(const MigratedTable& t);
std::string sql_name(std::string_view name);

// Values as both the copy and the check write them: a number in its shortest exact form, bytes
// (WKB) as lower-case hex.
std::string exact_number(double v);
std::string hex(std::string_view bytes);

}  // namespace traverse::db
