// The SQLite store: opening, the raw store, the session catalogue.
#include "db/sqlite_store.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>
#include <variant>

#include "db/geopackage_schema.hpp"
#include "db/gpkg_contents.hpp"
#include "db/iso_time.hpp"
#include "db/migrations.hpp"
#include "db/random_id.hpp"
#include "db/session_rows.hpp"

namespace traverse::db {
namespace {

std::filesystem::path prepared_dir(const std::string& data_dir) {
  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  if (ec) throw StoreError("cannot create data directory " + data_dir + ": " + ec.message());
  // SQLite would only say "unable to open database file" (it needs to write its WAL here).
  if (::access(data_dir.c_str(), W_OK) != 0)
    throw StoreError("the data directory " + data_dir + " is not writable (" +
                     std::strerror(errno) +
                     "): the store, its WAL and the uploads are written there");
  return data_dir;
}

// The file is migrated by the writer before any reader opens it.
std::string after_migration(sqlite::Connection& writer, std::string path) {
  apply_migrations(writer);
  return path;
}

bool raw_referenced(sqlite::Connection& c, const std::string& sha) {
  sqlite::Statement st(c,
                       "SELECT EXISTS (SELECT 1 FROM sessions WHERE raw_sha256 = ?1) OR "
                       "EXISTS (SELECT 1 FROM push_messages WHERE raw_sha256 = ?1)");
  st.bind(sha);
  return st.step() && st.integer(0) != 0;
}

}  // namespace

std::string geopackage_path(const std::string& data_dir) {
  return (std::filesystem::path(data_dir) / "traverse.gpkg").string();
}

bool sqlite_store_exists(const std::string& data_dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(geopackage_path(data_dir), ec);
}

std::unique_ptr<Store> open_sqlite_store(const std::string& data_dir,
                                         const SqliteStoreOptions& options) {
  return std::make_unique<SqliteStore>(data_dir, options);
}

std::unique_ptr<Store> open_sqlite_store(const std::string& data_dir) {
  return open_sqlite_store(data_dir, SqliteStoreOptions{});
}

SqliteStore::SqliteStore(const std::string& data_dir, const SqliteStoreOptions& options)
    : raw_(prepared_dir(data_dir) / "raw"),
      writer_(geopackage_path(data_dir), sqlite::Connection::Role::writer, options.busy_timeout_ms),
      readers_(after_migration(writer_, geopackage_path(data_dir)), options.read_connections,
               options.busy_timeout_ms) {}

RawRef SqliteStore::put_raw(std::string_view bytes) {
  return raw_.put(bytes);
}

std::string SqliteStore::read_raw(const std::string& sha256) const {
  return raw_.read(sha256);
}

void SqliteStore::drop_raw_if_unreferenced(const std::string& sha256) {
  if (!RawDirectory::is_sha256(sha256)) throw StoreError("not a SHA-256: " + sha256.substr(0, 80));
  // Under the write lock, like create_session's check that its raw file exists.
  std::lock_guard lock(write_mutex_);
  if (!raw_referenced(writer_, sha256)) raw_.remove(sha256);
}

int SqliteStore::drop_unreferenced_raw() {
  std::lock_guard lock(write_mutex_);
  raw_.remove_temporaries();
  int n = 0;
  for (const auto& sha : raw_.list()) {
    if (raw_referenced(writer_, sha)) continue;
    raw_.remove(sha);
    ++n;
  }
  return n;
}

CreateResult SqliteStore::create_session(const NewSession& s) {
  if (s.status != SessionStatus::queued && s.status != SessionStatus::live)
    throw StoreError("a new session is queued or live, not " + std::string(to_string(s.status)));
  if (s.format.empty()) throw StoreError("a new session needs its format");
  Write tx(*this);
  // Checked under the write lock: delete_session removes unreferenced raw files under it too.
  if (!raw_.contains(s.raw.sha256))
    throw StoreError("raw upload " + s.raw.sha256 + " is not in the raw store (put_raw first)");

  // A device token's session is compared with its own only: nothing of another token's comes
  // back to it (not even that the bytes or the id are known).
  const bool scoped = !s.token_id.empty();
  const std::string scope = scoped ? " AND token_id = ?" : "";
  if (!s.client_id.empty()) {
    sqlite::Statement st(writer_, std::string("SELECT ") + kSessionColumns +
                                      " FROM sessions WHERE device_id = ? AND client_id = ?" +
                                      scope + " ORDER BY created_at, id LIMIT 1");
    st.bind(s.device_id).bind(s.client_id);
    if (scoped) st.bind(s.token_id);
    if (st.step()) {
      auto existing = read_session(st);
      const bool same = existing.raw.sha256 == s.raw.sha256;
      return {same ? CreateOutcome::existing : CreateOutcome::conflict, std::move(existing)};
    }
  }
  if (s.status != SessionStatus::live) {
    // The same bytes uploaded again (a retry without an id, or under another id).
    sqlite::Statement st(writer_, std::string("SELECT ") + kSessionColumns +
                                      " FROM sessions WHERE raw_sha256 = ? AND status <> 'live'" +
                                      scope + " ORDER BY created_at, id LIMIT 1");
    st.bind(s.raw.sha256);
    if (scoped) st.bind(s.token_id);
    if (st.step()) return {CreateOutcome::existing, read_session(st)};
  }

  SessionRecord r = new_session_record(s);
  r.created_at = r.updated_at = now_iso();
  sqlite::Statement ins(writer_,
                        "INSERT INTO sessions (id, client_id, format, device_id, subject_id, "
                        "raw_sha256, raw_bytes, status, created_at, updated_at, params, token_id) "
                        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(r.id).bind(r.client_id).bind(r.format).bind(r.device_id).bind(r.subject_id);
  ins.bind(r.raw.sha256).bind(r.raw.bytes).bind(to_string(r.status)).bind(r.created_at);
  ins.bind(r.updated_at).bind(r.params_json).bind(r.token_id).run();
  if (s.status != SessionStatus::live) {
    sqlite::Statement job(writer_,
                          "INSERT INTO jobs (session_id, kind, status, created_at) "
                          "VALUES (?, ?, 'queued', ?)");
    job.bind(r.id).bind(to_string(JobKind::reconstruct)).bind(r.created_at).run();
    touch_contents(writer_, "jobs");
  }
  touch_contents(writer_, "sessions");
  tx.commit();
  return {CreateOutcome::created, std::move(r)};
}

std::optional<SessionRecord> SqliteStore::session(const std::string& id) const {
  auto c = readers_.acquire();
  return find_session(*c, id);
}

SessionPage SqliteStore::sessions(const SessionQuery& q) const {
  const int limit = std::clamp(q.limit, 1, 1000);
  auto c = readers_.acquire();
  std::string sql = std::string("SELECT ") + kSessionColumns + " FROM sessions WHERE 1 = 1";
  std::vector<std::variant<std::string, double>> args;
  if (!q.device_id.empty()) sql += " AND device_id = ?", args.emplace_back(q.device_id);
  if (!q.subject_id.empty()) sql += " AND subject_id = ?", args.emplace_back(q.subject_id);
  if (q.status) sql += " AND status = ?", args.emplace_back(std::string(to_string(*q.status)));
  // Overlap with [from, to]; a session whose times are not known yet does not match.
  if (q.from_unix) sql += " AND end_unix >= ?", args.emplace_back(*q.from_unix);
  if (q.to_unix) sql += " AND start_unix <= ?", args.emplace_back(*q.to_unix);
  if (q.bbox) {
    const auto& b = *q.bbox;
    sql += " AND max_lon >= ? AND min_lon <= ? AND max_lat >= ? AND min_lat <= ?";
    args.insert(args.end(), {b[0], b[2], b[1], b[3]});
  }
  if (!q.after.empty()) {
    // The cursor is "created_at|id" of the last row seen (a bare id is accepted too).
    std::string created_at, id;
    if (const auto bar = q.after.find('|'); bar != std::string::npos) {
      created_at = q.after.substr(0, bar), id = q.after.substr(bar + 1);
    } else {
      sqlite::Statement st(*c, "SELECT created_at FROM sessions WHERE id = ?");
      st.bind(q.after);
      if (!st.step())
        throw StoreError("invalid paging cursor: no session " + q.after.substr(0, 80));
      created_at = st.text(0), id = q.after;
    }
    sql += " AND (created_at < ? OR (created_at = ? AND id < ?))";
    args.insert(args.end(), {created_at, created_at, id});
  }
  sql += " ORDER BY created_at DESC, id DESC LIMIT ?";
  sqlite::Statement st(*c, sql);
  for (const auto& a : args) std::visit([&](const auto& v) { st.bind(v); }, a);
  st.bind(limit + 1);  // one more than asked says whether there is a next page

  SessionPage page;
  while (st.step()) {
    if (static_cast<int>(page.sessions.size()) == limit) {
      const auto& last = page.sessions.back();
      page.next = last.created_at + "|" + last.id;
      break;
    }
    page.sessions.push_back(read_session(st));
  }
  return page;
}

bool SqliteStore::delete_session(const std::string& id) {
  std::lock_guard lock(write_mutex_);
  std::set<std::string> raws;
  {
    sqlite::WriteTransaction tx(writer_);
    {
      sqlite::Statement st(writer_,
                           "SELECT raw_sha256 FROM sessions WHERE id = ?1 UNION "
                           "SELECT raw_sha256 FROM push_messages WHERE session_id = ?1");
      st.bind(id);
      while (st.step()) raws.insert(st.text(0));
    }
    if (raws.empty()) return false;
    for (const auto table : kFeatureTables) {
      sqlite::Statement del(writer_, "DELETE FROM " + std::string(table) + " WHERE session_id = ?");
      del.bind(id).run();
      if (writer_.changes() > 0) recompute_contents_extent(writer_, table);
    }
    for (const char* table : {"session_documents", "push_messages", "jobs"}) {
      sqlite::Statement del(writer_, std::string("DELETE FROM ") + table + " WHERE session_id = ?");
      del.bind(id).run();
    }
    sqlite::Statement del(writer_, "DELETE FROM sessions WHERE id = ?");
    del.bind(id).run();
    touch_contents(writer_, "sessions");
    tx.commit();
  }
  // Still under the write lock, so no create_session can take up a file between check and unlink.
  for (const auto& sha : raws)
    if (RawDirectory::is_sha256(sha) && !raw_referenced(writer_, sha)) raw_.remove(sha);
  return true;
}

bool SqliteStore::reprocess(const std::string& id, const std::string& params_json) {
  Write tx(*this);
  const auto now = now_iso();
  sqlite::Statement up(writer_,
                       "UPDATE sessions SET params = ?, status = 'queued', error = '', "
                       "updated_at = ? WHERE id = ?");
  up.bind(params_json.empty() ? "{}" : params_json).bind(now).bind(id).run();
  if (writer_.changes() == 0) return false;
  // A job still waiting will read the new parameters: one queued job per session is enough.
  sqlite::Statement job(writer_,
                        "INSERT INTO jobs (session_id, kind, status, created_at) "
                        "SELECT ?1, ?3, 'queued', ?2 WHERE NOT EXISTS "
                        "(SELECT 1 FROM jobs WHERE session_id = ?1 AND status = 'queued')");
  job.bind(id).bind(now).bind(to_string(JobKind::reconstruct)).run();
  touch_contents(writer_, "sessions");
  touch_contents(writer_, "jobs");
  tx.commit();
  return true;
}

std::string SqliteStore::trajectory_geojson(const std::string& id) const {
  auto c = readers_.acquire();
  sqlite::Statement st(*c, "SELECT trajectory_geojson FROM session_documents WHERE session_id = ?");
  st.bind(id);
  return st.step() ? st.text(0) : std::string();
}

std::int64_t SqliteStore::count_features(std::string_view table,
                                         const std::string& session_id) const {
  if (std::find(kFeatureTables.begin(), kFeatureTables.end(), table) == kFeatureTables.end())
    throw StoreError("count_features: '" + std::string(table.substr(0, 80)) +
                     "' is not a feature table (steps, trajectories, gnss_fixes, control_points)");
  auto c = readers_.acquire();
  std::string sql = "SELECT count(*) FROM " + std::string(table);
  if (!session_id.empty()) sql += " WHERE session_id = ?";
  sqlite::Statement st(*c, sql);
  if (!session_id.empty()) st.bind(session_id);
  st.step();
  return st.integer(0);
}

}  // namespace traverse::db
