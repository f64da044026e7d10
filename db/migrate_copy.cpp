// traverse migrate: the copy. One transaction on the target, under a lock that keeps other
// instances from writing meanwhile; the source is read as one snapshot.
#include <chrono>
#include <cstdio>

#include "db/gpkg_geometry.hpp"
#include "db/iso_time.hpp"
#include "db/migrate_source.hpp"
#include "db/migrate_store.hpp"
#include "db/migrate_tables.hpp"
#include "db/postgres/copy_in.hpp"
#include "db/postgres/schema.hpp"
#include "db/raw_directory.hpp"
#include "db/sha256.hpp"

namespace traverse::db {
namespace {

using Kind = MigratedColumn::Kind;

// Every table the copy writes, raw uploads and extents included.
std::string target_tables() {
  std::string s = "raw_uploads, session_extents";
  for (const auto& t : migrated_tables()) s += ", " + std::string(t.name);
  return s;
}

void refuse_unless_empty(pg::Connection& c, const std::string& uri) {
  std::string held;
  for (const auto& table :
       {std::string("raw_uploads"), std::string("sessions"), std::string("tokens"),
        std::string("subjects"), std::string("devices")}) {
    if (c.exec("SELECT EXISTS (SELECT 1 FROM " + table + ")").boolean(0, 0))
      held += (held.empty() ? "" : ", ") + table;
  }
  if (held.empty()) return;
  throw MigrationRefused(
      "the target " + pg::redacted(uri) + " already holds a Traverse store (rows in " + held +
      "): migrate copies into an empty database only, so that no session, token or id is "
      "mixed with another store's. Create an empty database (createdb -O USER NAME, or CREATE "
      "DATABASE NAME) and give its URI to --to; nothing was written");
}

[[noreturn]] void bad_value(const MigratedTable& t, const MigratedColumn& col,
                            const std::string& key, const std::string& expected) {
  throw StoreError("the source's " + std::string(t.name) + " row " + key + ": column " +
                   std::string(col.name) + " is not " + expected + "; nothing was written");
}

// One source row's field, in COPY's text format.
void copy_field(pg::CopyIn& out, sqlite::Statement& row, int i, const MigratedTable& t) {
  const auto& col = t.columns[static_cast<std::size_t>(i)];
  const int type = row.type(i);
  if (type == SQLITE_NULL) {
    out.null();
    return;
  }
  const bool numeric = type == SQLITE_INTEGER || type == SQLITE_FLOAT;
  switch (col.kind) {
    case Kind::text:
    case Kind::time:  // PostgreSQL reads the GeoPackage's ISO 8601 UTC text exactly
    case Kind::document:
      out.text(row.text(i));
      return;
    case Kind::integer:
      if (type != SQLITE_INTEGER) bad_value(t, col, row.text(0), "an integer");
      out.text(std::to_string(row.integer(i)));
      return;
    case Kind::real:
      if (!numeric) bad_value(t, col, row.text(0), "a number");
      out.text(exact_number(row.real(i)));
      return;
    case Kind::boolean:
      if (type != SQLITE_INTEGER) bad_value(t, col, row.text(0), "a boolean (0 or 1)");
      out.text(row.integer(i) != 0 ? "t" : "f");
      return;
    case Kind::geometry: {
      const std::string blob = row.blob(i);
      const auto wkb = gpkg_wkb(blob);
      if (!wkb) bad_value(t, col, row.text(0), "a GeoPackage geometry");
      out.text("SRID=4326;" + hex(*wkb));  // hex WKB, as PostGIS reads geometry text
      return;
    }
  }
}

std::int64_t copy_table(sqlite::Connection& source, pg::Connection& target,
                        const MigratedTable& t) {
  const std::string columns = column_list(t);
  sqlite::Statement rows(source, "SELECT " + columns + " FROM " + std::string(t.name) +
                                     " ORDER BY " + sql_name(t.columns.front().name));
  pg::CopyIn out(target, t.name, columns);
  const int n = static_cast<int>(t.columns.size());
  while (rows.step()) {
    for (int i = 0; i < n; ++i) copy_field(out, rows, i, t);
    out.end_row();
  }
  return out.finish();
}

std::string modified_at(const std::filesystem::path& p) {
  std::error_code ec;
  const auto t = std::filesystem::last_write_time(p, ec);
  if (ec) return now_iso();
  const auto sys = std::chrono::file_clock::to_sys(t);
  return iso_utc(std::chrono::duration<double>(sys.time_since_epoch()).count());
}

// The raw uploads, one statement each (a bytea parameter sent as binary): an upload may be
// large, and no more than one is held in memory at a time.
void copy_raw(const MigrationSource& s, pg::Connection& c, MigrationCopied& copied) {
  const RawDirectory raw(s.raw_dir);
  for (const auto& sha : s.raw) {
    const std::string bytes = raw.read(sha);
    if (sha256_hex(bytes) != sha)
      throw StoreError("the raw upload " + s.raw_path(sha).string() +
                       " does not hash to its name (the file is damaged); nothing was written");
    c.exec("INSERT INTO raw_uploads (sha256, bytes, data, created_at) VALUES ($1, $2, $3, $4)",
           pg::Params()
               .add(sha)
               .add(static_cast<std::int64_t>(bytes.size()))
               .add_bytes(bytes)
               .add(modified_at(s.raw_path(sha))));
    ++copied.raw_uploads;
    copied.raw_bytes += static_cast<std::int64_t>(bytes.size());
  }
}

// The next id after the largest ever given: the GeoPackage's AUTOINCREMENT never reuses the id
// of a deleted row (a WFS client may hold it), and neither does the copy.
void set_identity(sqlite::Connection& source, pg::Connection& c, const MigratedTable& t) {
  const std::string key(t.columns.front().name), table(t.name);
  std::int64_t last = 0;
  {
    sqlite::Statement st(source, "SELECT max(" + sql_name(key) + ") FROM " + table);
    if (st.step() && !st.is_null(0)) last = st.integer(0);
  }
  {
    sqlite::Statement st(source, "SELECT seq FROM sqlite_sequence WHERE name = ?");
    st.bind(table);
    if (st.step() && !st.is_null(0)) last = std::max(last, st.integer(0));
  }
  // setval(seq, n, true): the next is n + 1; setval(seq, 1, false): the next is 1.
  c.exec("SELECT setval(pg_get_serial_sequence($1, $2), $3, $4)",
         pg::Params().add(table).add(key).add(last > 0 ? last : 1).add(last > 0));
}

// The PostGIS store keeps each session's extent per layer; the GeoPackage only the layer's.
void fill_extents(pg::Connection& c, const MigratedTable& t) {
  const std::string table(t.name);
  c.exec(
      "INSERT INTO session_extents (session_id, table_name, min_x, min_y, max_x, max_y) "
      "SELECT session_id, $1, ST_XMin(e), ST_YMin(e), ST_XMax(e), ST_YMax(e) FROM "
      "(SELECT session_id, ST_Extent(geom) AS e FROM " +
          table + " GROUP BY session_id) s WHERE e IS NOT NULL",
      pg::Params().add(table));
}

std::string seconds_since(std::chrono::steady_clock::time_point t0) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return buf;
}

}  // namespace

MigrationCopied migrate_store(const std::string& from, const std::string& to_uri,
                              const MigrationLog& log) {
  const auto say = [&](const std::string& line) {
    if (log) log(line);
  };
  MigrationSource source = open_migration_source(from);
  pg::Connection c(to_uri);
  const int known = static_cast<int>(pg::schema_migrations().size());
  if (const int v = pg::schema_version(c); v > known)
    throw MigrationRefused("the target " + pg::redacted(to_uri) + " is at schema version " +
                           std::to_string(v) + ", newer than this program knows (" +
                           std::to_string(known) + "): use the traverse that made it");
  pg::apply_migrations(c);  // an empty database gets the schema, as open_store would make it

  MigrationCopied copied;
  pg::Transaction tx(c);
  // Instances already running on the target wait (reads go on) until the copy is committed.
  c.exec("LOCK TABLE " + target_tables() + " IN EXCLUSIVE MODE");
  refuse_unless_empty(c, to_uri);

  auto t0 = std::chrono::steady_clock::now();
  copy_raw(source, c, copied);
  say("raw_uploads: " + std::to_string(copied.raw_uploads) + " uploads, " +
      std::to_string(copied.raw_bytes) + " bytes (" + seconds_since(t0) + " s)");
  for (const auto& t : migrated_tables()) {
    t0 = std::chrono::steady_clock::now();
    const auto n = copy_table(*source.db, c, t);
    if (t.identity) set_identity(*source.db, c, t);
    if (t.features) fill_extents(c, t);
    copied.rows.emplace_back(std::string(t.name), n);
    say(std::string(t.name) + ": " + std::to_string(n) + " rows (" + seconds_since(t0) + " s)");
  }
  // A job the source's server was running when it stopped: its lease has run out, so the first
  // instance to look claims it again (as the GeoPackage server requeues it when it starts).
  c.exec("UPDATE jobs SET lease_until = now() WHERE status = 'processing'");
  pg::bump_generation(c);
  tx.commit();
  return copied;
}

}  // namespace traverse::db
