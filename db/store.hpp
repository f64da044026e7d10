#pragma once
// Storage, in facets: the raw store (uploads byte for byte, content-addressed), the session
// catalogue (sessions, push messages, results), the job queue, the accounts (subjects, devices,
// tokens) and the feature reader (GeoPackage tables steps, trajectories, gnss_fixes,
// control_points). Each facet says which of its writes are one transaction; none hands out a
// backend's handles, so a transaction is always one call.
//
// A backend implements the write facets in one class (SqliteStore, sqlite_store.hpp): they share
// one database, and some contracts span them (a raw file is referenced by sessions; a finished
// job writes the catalogue's result). Store is that whole; a component takes only the facet it
// uses (auth the accounts, the walls the catalogue). The feature reader is an object of its own
// on the read side, handed out by features().
//
// Every method is safe to call from several threads at once (the server's request handlers and
// its workers share one Store). Errors are thrown as StoreError.
#include <memory>
#include <string>

#include "db/accounts.hpp"
#include "db/catalogue.hpp"
#include "db/feature_reader.hpp"
#include "db/job_queue.hpp"
#include "db/raw_store.hpp"

namespace traverse::db {

class Store : public RawStore, public Catalogue, public JobQueue, public Accounts {
 public:
  // The stored features for the read paths (WFS, OGC API – Features, exports).
  virtual const FeatureReader& features() const = 0;
};

// Opens the store `spec` names: a PostgreSQL URI (postgresql://… or postgres://…, the
// PostgreSQL/PostGIS store of postgres/store.hpp) or a data directory (DIR/traverse.gpkg, the
// GeoPackage). Creates and migrates its schema as needed.
std::unique_ptr<Store> open_store(const std::string& spec);
// The same, a PostgreSQL store opened with these options (a data directory ignores them).
struct PgStoreOptions;
std::unique_ptr<Store> open_store(const std::string& spec, const PgStoreOptions& postgres);
// Whether `spec` names a PostgreSQL store.
bool is_postgres_store(const std::string& spec);

// Opens (creating and migrating as needed) DIR/traverse.gpkg and DIR/raw/.
std::unique_ptr<Store> open_sqlite_store(const std::string& data_dir);
// Whether DIR holds a store already (open_sqlite_store would not have to create one).
bool sqlite_store_exists(const std::string& data_dir);

}  // namespace traverse::db
