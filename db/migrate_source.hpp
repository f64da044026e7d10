#pragma once
// The store `traverse migrate` moves: DIR/traverse.gpkg, checked to be a Traverse GeoPackage at
// this program's schema version and read as one snapshot, and the raw uploads in DIR/raw/.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "db/sqlite_connection.hpp"

namespace traverse::db {

struct MigrationSource {
  std::filesystem::path gpkg, data_dir, raw_dir;
  std::unique_ptr<sqlite::Connection> db;  // query-only, inside a read transaction
  std::vector<std::string> raw;            // the SHA-256 of every raw upload in raw_dir

  MigrationSource() = default;
  MigrationSource(MigrationSource&&) = default;
  ~MigrationSource();
  std::filesystem::path raw_path(const std::string& sha256) const;
};

// `from`: DIR/traverse.gpkg or DIR. MigrationRefused for a path that is not a Traverse
// GeoPackage, one at another schema version, or one whose sessions refer to raw uploads that
// are not in DIR/raw/.
MigrationSource open_migration_source(const std::string& from);

}  // namespace traverse::db
