#pragma once
// Moving a store (`traverse migrate`): a GeoPackage store (DIR/traverse.gpkg and the raw uploads
// in DIR/raw/) copied into an empty PostgreSQL/PostGIS store, every row with its ids, in one
// transaction; then checked, table by table, against the source.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "db/store_error.hpp"

namespace traverse::db {

// A migration that may not start, said before anything is written: the source is not a
// Traverse GeoPackage at this program's schema version, or the target already holds a store.
// The message says why and what to do.
struct MigrationRefused : StoreError {
  using StoreError::StoreError;
};

using MigrationLog = std::function<void(const std::string& line)>;

struct MigrationCopied {
  std::int64_t raw_uploads = 0, raw_bytes = 0;
  std::vector<std::pair<std::string, std::int64_t>> rows;  // per table, in copy order
};

// Copies `from` (DIR/traverse.gpkg, or DIR) into the PostgreSQL store `to_uri`, creating its
// schema if the database is empty. One transaction: when anything fails (StoreError), the
// target keeps no row of it. `log` hears a line per table copied.
MigrationCopied migrate_store(const std::string& from, const std::string& to_uri,
                              const MigrationLog& log = {});

// The comparison of the copy with its source.
struct MigrationCheck {
  struct Count {
    std::string table;
    std::int64_t source = 0, target = 0;
  };
  std::vector<Count> counts;             // rows per table in both stores (raw_uploads: files)
  std::vector<std::string> differences;  // what differs; empty when the copy is the same
  std::vector<std::string> notes;        // what could not be compared, and why
  bool same() const { return differences.empty(); }
};

// Compares every row of every migrated table (timestamps as the GeoPackage writes them,
// geometries as WKB, documents and raw uploads by SHA-256), then reads both stores through the
// Store interface: the same trajectory documents, and the same first page of each feature table.
MigrationCheck check_migration(const std::string& from, const std::string& to_uri);

}  // namespace traverse::db
