#pragma once
// A fresh PostgreSQL database (with PostGIS) for one test, on the cluster ctest starts before
// the tests (tests/pg_cluster.py, fixture `postgres`): its admin URI is in
// $TRAVERSE_TEST_PG_DIR/uri. Run by hand, set TRAVERSE_TEST_PG_DIR to a directory that
// `tests/pg_cluster.py start DIR` made.
#include <atomic>
#include <fstream>
#include <optional>
#include <string>

#include "db/postgres/connection.hpp"
#include "db/random_id.hpp"

namespace traverse::testing {

// The cluster's admin URI, or nullopt with `why` set.
inline std::optional<std::string> pg_admin_uri(std::string* why) {
  const char* dir = std::getenv("TRAVERSE_TEST_PG_DIR");
  if (!dir || !*dir) {
    *why =
        "TRAVERSE_TEST_PG_DIR is not set (run through ctest, which starts a PostgreSQL; or "
        "tests/pg_cluster.py start DIR and set TRAVERSE_TEST_PG_DIR=DIR)";
    return std::nullopt;
  }
  std::ifstream in(std::string(dir) + "/uri");
  std::string uri;
  if (!std::getline(in, uri) || uri.empty()) {
    *why = std::string("no PostgreSQL cluster in ") + dir +
           " (PostgreSQL 15 or PostGIS not installed? see the postgres.start test's output)";
    return std::nullopt;
  }
  return uri;
}

// A new empty database with PostGIS; its URI. nullopt (with `why`) when there is no cluster.
inline std::optional<std::string> fresh_pg_database(std::string* why) {
  const auto admin = pg_admin_uri(why);
  if (!admin) return std::nullopt;
  const std::string name = "t_" + db::random_hex(16);
  db::pg::Connection c(*admin);
  c.exec("CREATE DATABASE " + name + " TEMPLATE traverse_template");
  return admin->substr(0, admin->rfind('/') + 1) + name;
}

}  // namespace traverse::testing
