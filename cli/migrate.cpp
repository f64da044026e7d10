// traverse migrate: a GeoPackage store copied into PostgreSQL/PostGIS, and the copy checked.
#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "cli/cli.hpp"
#include "db/migrate_store.hpp"
#include "db/postgres/connection.hpp"

namespace traverse::cli {
namespace {

constexpr const char* kHelp =
    R"(usage: traverse migrate --from DIR/traverse.gpkg --to postgresql://USER:PASSWORD@HOST/DB
       traverse migrate --check --from DIR/traverse.gpkg --to postgresql://…
Copies a GeoPackage store into an empty PostgreSQL/PostGIS store, for several `traverse serve
--store postgresql://…` instances to share, then checks the copy.

What it copies, with every id as it was: the sessions and their trajectory documents, the jobs,
the push messages of live sessions, devices, subjects and tokens (their SHA-256, as stored:
every token keeps working), the four feature tables (steps, trajectories, gnss_fixes,
control_points) with the same fids, and every raw upload in DIR/raw/ (into the database). Each
session's extent per layer is computed from its features; the ids given next continue after
the largest ever given. Timestamps move exactly (milliseconds). It is one transaction: when
anything fails, the target keeps no row of it. The source is not changed.

What it refuses (exit 2, nothing written): a --from that is not a Traverse GeoPackage, or one at
another schema version than this program's (start this traverse on an older one once first);
a store whose sessions refer to raw uploads missing from DIR/raw/; a target that already holds
sessions, tokens, subjects, devices or raw uploads (give an empty database: createdb NAME). An
empty database gets the schema first; it needs PostGIS (Debian: postgresql-15-postgis-3).

Stop the servers on the GeoPackage first: what they write after the copy began is not copied.

How to check the result: migrate prints the rows of every table in both stores and compares
every row (timestamps as written, geometries as WKB, documents and raw uploads by SHA-256),
then reads both through the server's store interface (session records, trajectory documents,
the first page of each layer). It exits 0 when the copy is the same, 1 when anything differs
(listed). --check runs only this comparison again, until servers write to either store.

The URI's password is never printed. Options:
  --from PATH   the GeoPackage (DIR/traverse.gpkg, or the data directory DIR)
  --to URI      the PostgreSQL store (postgresql:// or postgres://; libpq reads PGPASSWORD and
                ~/.pgpass too, which keeps the password out of the command line)
  --check       compare only, copy nothing
)";

void print_check(const db::MigrationCheck& check) {
  std::printf("%-20s %12s %12s\n", "TABLE", "GEOPACKAGE", "POSTGRESQL");
  for (const auto& c : check.counts)
    std::printf("%-20s %12lld %12lld%s\n", c.table.c_str(), static_cast<long long>(c.source),
                static_cast<long long>(c.target), c.source == c.target ? "" : "  differs");
  for (const auto& n : check.notes) std::printf("note: %s\n", n.c_str());
  for (const auto& d : check.differences) std::printf("differs: %s\n", d.c_str());
}

}  // namespace

int migrate_main(const Args& args) {
  std::string from, to, value;
  bool check_only = false;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (asks_for_help(a)) return print_help(kHelp);
      if (take_option(args, i, "--from", value)) {
        from = value;
      } else if (take_option(args, i, "--to", value)) {
        to = value;
      } else if (a == "--check") {
        check_only = true;
      } else {
        throw std::invalid_argument("unexpected argument '" + a +
                                    "' (see traverse migrate --help)");
      }
    }
    if (from.empty()) throw std::invalid_argument("--from DIR/traverse.gpkg is required");
    if (to.empty()) throw std::invalid_argument("--to postgresql://… is required");
    if (!db::pg::is_postgres_uri(to))
      throw std::invalid_argument("--to: expected a postgresql:// or postgres:// URI, found '" +
                                  db::pg::redacted(to) + "'");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "traverse migrate: %s\n", e.what());
    return kExitBadInput;
  }
  const std::string shown = db::pg::redacted(to);
  try {
    if (!check_only) {
      std::printf("copying %s to %s\n", from.c_str(), shown.c_str());
      const auto t0 = std::chrono::steady_clock::now();
      db::migrate_store(from, to, [](const std::string& line) {
        std::printf("  %s\n", line.c_str());
        std::fflush(stdout);
      });
      std::printf("copied in %.1f s (committed); checking the copy\n",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    const auto check = db::check_migration(from, to);
    print_check(check);
    if (!check.same()) {
      std::fprintf(stderr,
                   "traverse migrate: the copy in %s differs from %s (%zu difference(s) above)\n",
                   shown.c_str(), from.c_str(), check.differences.size());
      return kExitFailure;
    }
    std::printf("the copy in %s is the same as %s\n", shown.c_str(), from.c_str());
    return kExitOk;
  } catch (const db::MigrationRefused& e) {
    std::fprintf(stderr, "traverse migrate: refused: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "traverse migrate: %s%s\n", e.what(),
                 check_only ? "" : " (the copy was rolled back: the target holds none of it)");
    return kExitFailure;
  }
}

}  // namespace traverse::cli
