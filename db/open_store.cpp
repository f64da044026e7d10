// The store a --store value names.
#include "db/postgres/store.hpp"
#include "db/store.hpp"

namespace traverse::db {

bool is_postgres_store(const std::string& spec) {
  return pg::is_postgres_uri(spec);
}

std::unique_ptr<Store> open_store(const std::string& spec) {
  return open_store(spec, PgStoreOptions{});
}

std::unique_ptr<Store> open_store(const std::string& spec, const PgStoreOptions& postgres) {
  if (is_postgres_store(spec)) return open_postgres_store(spec, postgres);
  return open_sqlite_store(spec);
}

}  // namespace traverse::db
