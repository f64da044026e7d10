#include "db/migrate_source.hpp"

#include <fstream>
#include <set>

#include "db/geopackage_schema.hpp"
#include "db/migrate_store.hpp"
#include "db/migrations.hpp"
#include "db/raw_directory.hpp"

namespace traverse::db {
namespace {

constexpr int kBusyTimeoutMs = 10000;

// Whether the file starts as every SQLite database does.
bool sqlite_header(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[16] = {};
  in.read(magic, sizeof magic);
  return in.gcount() == sizeof magic &&
         std::string_view(magic, sizeof magic) == std::string_view("SQLite format 3\0", 16);
}

std::int64_t pragma(sqlite::Connection& c, const char* name) {
  sqlite::Statement st(c, std::string("PRAGMA ") + name);
  return st.step() ? st.integer(0) : 0;
}

bool has_table(sqlite::Connection& c, const std::string& name) {
  sqlite::Statement st(c, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
  st.bind(name);
  return st.step();
}

void check_traverse_geopackage(sqlite::Connection& c, const std::string& path) {
  const std::string not_ours = path + " is not a Traverse store: ";
  if (pragma(c, "application_id") != kGpkgApplicationId)
    throw MigrationRefused(not_ours +
                           "it is an SQLite database but not a GeoPackage (application_id is not "
                           "GPKG); --from takes the traverse.gpkg of a Traverse data directory");
  if (!has_table(c, "traverse_schema") || !has_table(c, "sessions"))
    throw MigrationRefused(
        not_ours +
        "it is a GeoPackage without Traverse's tables (no traverse_schema, no "
        "sessions); --from takes the traverse.gpkg of a Traverse data directory");
  const int version = schema_version(c);
  const int known = static_cast<int>(schema_migrations().size());
  if (version < known)
    throw MigrationRefused(path + " is at schema version " + std::to_string(version) +
                           ", older than this program's (" + std::to_string(known) +
                           "): start this traverse on it once (traverse serve --data DIR, or "
                           "traverse token list --data DIR), which brings it to version " +
                           std::to_string(known) + ", then migrate");
  if (version > known)
    throw MigrationRefused(path + " is at schema version " + std::to_string(version) +
                           ", newer than this program knows (" + std::to_string(known) +
                           "): migrate it with the traverse that wrote it");
}

// Every raw upload a session or push message refers to must be there to be copied.
void check_raw_present(MigrationSource& s) {
  const std::set<std::string> present(s.raw.begin(), s.raw.end());
  sqlite::Statement st(*s.db,
                       "SELECT raw_sha256, session_id FROM ("
                       "SELECT raw_sha256, id AS session_id FROM sessions UNION ALL "
                       "SELECT raw_sha256, session_id FROM push_messages) ORDER BY 2");
  std::int64_t missing = 0;
  std::string first;
  while (st.step())
    if (!present.count(st.text(0)) && missing++ == 0)
      first = "session " + st.text(1) + " refers to " + st.text(0);
  if (missing > 0)
    throw MigrationRefused(std::to_string(missing) +
                           " raw upload(s) the catalogue refers to are "
                           "not in " +
                           s.raw_dir.string() + " (" + first +
                           "): the copy would lose them; restore DIR/raw/ from the backup of the "
                           "data directory, or delete those sessions first");
}

}  // namespace

MigrationSource::~MigrationSource() {
  if (!db) return;
  try {
    db->exec("COMMIT");  // ends the read snapshot
  } catch (const StoreError&) {
  }
}

std::filesystem::path MigrationSource::raw_path(const std::string& sha256) const {
  return raw_dir / sha256.substr(0, 2) / sha256;
}

MigrationSource open_migration_source(const std::string& from) {
  namespace fs = std::filesystem;
  MigrationSource s;
  std::error_code ec;
  s.gpkg = fs::is_directory(from, ec) ? fs::path(from) / "traverse.gpkg" : fs::path(from);
  s.data_dir = s.gpkg.parent_path().empty() ? fs::path(".") : s.gpkg.parent_path();
  s.raw_dir = s.data_dir / "raw";
  const std::string path = s.gpkg.string();
  if (!fs::is_regular_file(s.gpkg, ec))
    throw MigrationRefused(path +
                           ": no such file; --from takes DIR/traverse.gpkg (or DIR) of a "
                           "Traverse data directory");
  if (!sqlite_header(s.gpkg))
    throw MigrationRefused(path +
                           " is not a Traverse store: not an SQLite database (a "
                           "GeoPackage is one); --from takes the traverse.gpkg of a Traverse "
                           "data directory");
  s.db =
      std::make_unique<sqlite::Connection>(path, sqlite::Connection::Role::reader, kBusyTimeoutMs);
  check_traverse_geopackage(*s.db, path);
  // One snapshot for the whole copy and check (WAL): a server still writing is not half seen.
  s.db->exec("BEGIN");
  schema_version(
      *s.db);  // the snapshot starts with the first read, before the raw files are listed
  if (fs::is_directory(s.raw_dir, ec)) s.raw = RawDirectory(s.raw_dir).list();
  check_raw_present(s);
  return s;
}

}  // namespace traverse::db
