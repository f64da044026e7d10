// PLACEHOLDER: the PostgreSQL store's opening; its facets land next.
#include "db/postgres/store.hpp"

#include "db/postgres/schema.hpp"

namespace traverse::db {

std::unique_ptr<Store> open_postgres_store(const std::string& uri, const PgStoreOptions& options) {
  return std::make_unique<PgStore>(uri, options);
}

}  // namespace traverse::db
