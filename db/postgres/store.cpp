// The PostgreSQL store: opening, the raw store, the session catalogue.
#include "db/postgres/store.hpp"

#include <algorithm>
#include <set>

#include "base/utc_time.hpp"
#include "db/geopackage_schema.hpp"
#include "db/postgres/schema.hpp"
#include "db/postgres/session_rows.hpp"
#include "db/random_id.hpp"
#include "db/raw_directory.hpp"

namespace traverse::db {
namespace {

using pg::Params;

// Serialises the creation of sessions across instances (pg_advisory_xact_lock): the same bytes
// or client id racing to two instances make one session. A creation is a few statements.
constexpr std::int64_t kCreateSessionLock = 0x7472617600000001;

// SQLSTATE 23503: a row another one still refers to (a raw upload a session took meanwhile).
bool still_referenced(const pg::Error& e) {
  return e.sqlstate == "23503";
}

// Deletes the raw upload unless a session or push message refers to it; true when it went.
bool drop_if_unreferenced(pg::Connection& c, const std::string& sha) {
  try {
    const auto r = c.exec(
        "DELETE FROM raw_uploads WHERE sha256 = $1 AND "
        "NOT EXISTS (SELECT 1 FROM sessions WHERE raw_sha256 = $1) AND "
        "NOT EXISTS (SELECT 1 FROM push_messages WHERE raw_sha256 = $1)",
        Params().add(sha));
    return r.affected() > 0;
  } catch (const pg::Error& e) {
    if (still_referenced(e)) return false;  // the foreign key kept it: a session has it now
    throw;
  }
}

}  // namespace

std::unique_ptr<Store> open_postgres_store(const std::string& uri, const PgStoreOptions& options) {
  return std::make_unique<PgStore>(uri, options);
}

PgStore::PgStore(const std::string& uri, const PgStoreOptions& options)
    : options_(options), pool_(uri, options.connections), features_(pool_) {
  {
    auto c = pool_.acquire();
    pg::apply_migrations(*c);
  }
  renewer_ = std::thread([this] { renew_leases(); });
}

PgStore::~PgStore() {
  {
    std::lock_guard lock(held_mu_);
    stopping_ = true;
  }
  held_cv_.notify_all();
  renewer_.join();
}

RawRef PgStore::put_raw(std::string_view bytes) {
  RawRef ref{sha256_hex(bytes), static_cast<std::int64_t>(bytes.size())};
  auto c = pool_.acquire();
  // Committed (and so durable, synchronous_commit) before the call returns.
  c->exec(
      "INSERT INTO raw_uploads (sha256, bytes, data) VALUES ($1, $2, $3) "
      "ON CONFLICT (sha256) DO NOTHING",
      Params().add(ref.sha256).add(ref.bytes).add_bytes(bytes));
  return ref;
}

std::string PgStore::read_raw(const std::string& sha256) const {
  if (!RawDirectory::is_sha256(sha256)) throw StoreError("not a SHA-256: " + sha256.substr(0, 80));
  auto c = pool_.acquire();
  const auto r = c->exec("SELECT data FROM raw_uploads WHERE sha256 = $1", Params().add(sha256));
  if (!r.rows()) throw StoreError("raw upload " + sha256 + " is not in the store");
  return r.bytes(0, 0);
}

void PgStore::drop_raw_if_unreferenced(const std::string& sha256) {
  if (!RawDirectory::is_sha256(sha256)) throw StoreError("not a SHA-256: " + sha256.substr(0, 80));
  auto c = pool_.acquire();
  drop_if_unreferenced(*c, sha256);
}

int PgStore::drop_unreferenced_raw() {
  // Only uploads older than any request: another instance may be between put_raw and its
  // session right now (an upload's body has minutes at most; an hour leaves no doubt).
  auto c = pool_.acquire();
  const auto r = c->exec(
      "SELECT sha256 FROM raw_uploads r WHERE created_at < now() - interval '1 hour' AND "
      "NOT EXISTS (SELECT 1 FROM sessions WHERE raw_sha256 = r.sha256) AND "
      "NOT EXISTS (SELECT 1 FROM push_messages WHERE raw_sha256 = r.sha256)");
  int n = 0;
  for (int i = 0; i < r.rows(); ++i) n += drop_if_unreferenced(*c, r.text(i, 0));
  return n;
}

CreateResult PgStore::create_session(const NewSession& s) {
  if (s.status != SessionStatus::queued && s.status != SessionStatus::live)
    throw StoreError("a new session is queued or live, not " + std::string(to_string(s.status)));
  if (s.format.empty()) throw StoreError("a new session needs its format");
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  c->exec("SELECT pg_advisory_xact_lock($1)", Params().add(kCreateSessionLock));
  if (!c->exec("SELECT 1 FROM raw_uploads WHERE sha256 = $1", Params().add(s.raw.sha256)).rows())
    throw StoreError("raw upload " + s.raw.sha256 + " is not in the raw store (put_raw first)");

  // A device token's session is compared with its own only (catalogue.hpp).
  const bool scoped = !s.token_id.empty();
  if (!s.client_id.empty()) {
    Params p;
    std::string sql = std::string("SELECT ") + pg::kSessionColumns +
                      " FROM sessions WHERE device_id = " + p.put(s.device_id) +
                      " AND client_id = " + p.put(s.client_id);
    if (scoped) sql += " AND token_id = " + p.put(s.token_id);
    const auto r = c->exec(sql + " ORDER BY created_at, id LIMIT 1", p);
    if (r.rows()) {
      auto existing = pg::read_session(r, 0);
      const bool same = existing.raw.sha256 == s.raw.sha256;
      return {same ? CreateOutcome::existing : CreateOutcome::conflict, std::move(existing)};
    }
  }
  if (s.status != SessionStatus::live) {
    Params p;
    std::string sql = std::string("SELECT ") + pg::kSessionColumns +
                      " FROM sessions WHERE raw_sha256 = " + p.put(s.raw.sha256) +
                      " AND status <> 'live'";
    if (scoped) sql += " AND token_id = " + p.put(s.token_id);
    const auto r = c->exec(sql + " ORDER BY created_at, id LIMIT 1", p);
    if (r.rows()) return {CreateOutcome::existing, pg::read_session(r, 0)};
  }

  SessionRecord rec = new_session_record(s);
  // The database's clock, so that instances on several machines order sessions alike.
  const auto r = c->exec(
      "INSERT INTO sessions (id, client_id, format, device_id, subject_id, raw_sha256, raw_bytes, "
      "status, created_at, updated_at, params, token_id) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, "
      "date_trunc('milliseconds', now()), date_trunc('milliseconds', now()), $9, $10) "
      "RETURNING traverse_iso(created_at)",
      Params()
          .add(rec.id)
          .add(rec.client_id)
          .add(rec.format)
          .add(rec.device_id)
          .add(rec.subject_id)
          .add(rec.raw.sha256)
          .add(rec.raw.bytes)
          .add(to_string(rec.status))
          .add(rec.params_json)
          .add(rec.token_id));
  rec.created_at = rec.updated_at = r.text(0, 0);
  if (s.status != SessionStatus::live)
    c->exec(
        "INSERT INTO jobs (session_id, kind, status, created_at) VALUES ($1, $2, 'queued', now())",
        Params().add(rec.id).add(to_string(JobKind::reconstruct)));
  pg::bump_generation(*c);
  tx.commit();
  return {CreateOutcome::created, std::move(rec)};
}

std::optional<SessionRecord> PgStore::session(const std::string& id) const {
  auto c = pool_.acquire();
  return pg::find_session(*c, id);
}

SessionPage PgStore::sessions(const SessionQuery& q) const {
  const int limit = std::clamp(q.limit, 1, 1000);
  auto c = pool_.acquire();
  Params p;
  std::string sql = std::string("SELECT ") + pg::kSessionColumns + " FROM sessions WHERE true";
  if (!q.device_id.empty()) sql += " AND device_id = " + p.put(q.device_id);
  if (!q.subject_id.empty()) sql += " AND subject_id = " + p.put(q.subject_id);
  if (q.status) sql += " AND status = " + p.put(to_string(*q.status));
  // Overlap with [from, to]; a session whose times are not known yet does not match.
  if (q.from_unix) sql += " AND end_unix >= " + p.put(*q.from_unix);
  if (q.to_unix) sql += " AND start_unix <= " + p.put(*q.to_unix);
  if (q.bbox) {
    const auto& b = *q.bbox;
    sql += " AND max_lon >= " + p.put(b[0]);
    sql += " AND min_lon <= " + p.put(b[2]);
    sql += " AND max_lat >= " + p.put(b[1]);
    sql += " AND min_lat <= " + p.put(b[3]);
  }
  if (!q.after.empty()) {
    // The cursor is "created_at|id" of the last row seen (a bare id is accepted too).
    std::string created_at, id;
    if (const auto bar = q.after.find('|'); bar != std::string::npos) {
      created_at = q.after.substr(0, bar), id = q.after.substr(bar + 1);
      if (!base::parse_iso8601_lenient(created_at))
        throw StoreError("invalid paging cursor: " + q.after.substr(0, 80));
    } else {
      const auto r = c->exec("SELECT traverse_iso(created_at) FROM sessions WHERE id = $1",
                             Params().add(q.after));
      if (!r.rows()) throw StoreError("invalid paging cursor: no session " + q.after.substr(0, 80));
      created_at = r.text(0, 0), id = q.after;
    }
    const std::string at = p.put(created_at);
    sql += " AND (created_at < " + at + "::timestamptz OR (created_at = " + at +
           "::timestamptz AND id < " + p.put(id) + "))";
  }
  // One more than asked says whether there is a next page.
  sql += " ORDER BY created_at DESC, id DESC LIMIT " + p.put(limit + 1);
  const auto r = c->exec(sql, p);
  SessionPage page;
  for (int i = 0; i < r.rows(); ++i) {
    if (static_cast<int>(page.sessions.size()) == limit) {
      const auto& last = page.sessions.back();
      page.next = last.created_at + "|" + last.id;
      break;
    }
    page.sessions.push_back(pg::read_session(r, i));
  }
  return page;
}

bool PgStore::delete_session(const std::string& id) {
  auto c = pool_.acquire();
  std::set<std::string> raws;
  {
    pg::Transaction tx(*c);
    const auto r = c->exec(
        "SELECT raw_sha256 FROM sessions WHERE id = $1 UNION "
        "SELECT raw_sha256 FROM push_messages WHERE session_id = $1",
        Params().add(id));
    for (int i = 0; i < r.rows(); ++i) raws.insert(r.text(i, 0));
    if (raws.empty()) return false;
    // Its features, documents, extents, jobs and push messages go with it (ON DELETE CASCADE).
    c->exec("DELETE FROM sessions WHERE id = $1", Params().add(id));
    pg::bump_generation(*c);
    tx.commit();
  }
  for (const auto& sha : raws) drop_if_unreferenced(*c, sha);
  return true;
}

bool PgStore::reprocess(const std::string& id, const std::string& params_json) {
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  const auto up = c->exec(
      "UPDATE sessions SET params = $1, status = 'queued', error = '', "
      "updated_at = date_trunc('milliseconds', now()) WHERE id = $2",
      Params().add(params_json.empty() ? "{}" : params_json).add(id));
  if (up.affected() == 0) return false;
  // A job still waiting will read the new parameters: one queued job per session is enough.
  c->exec(
      "INSERT INTO jobs (session_id, kind, status, created_at) SELECT $1, $2, 'queued', now() "
      "WHERE NOT EXISTS (SELECT 1 FROM jobs WHERE session_id = $1 AND status = 'queued')",
      Params().add(id).add(to_string(JobKind::reconstruct)));
  pg::bump_generation(*c);
  tx.commit();
  return true;
}

std::string PgStore::trajectory_geojson(const std::string& id) const {
  auto c = pool_.acquire();
  const auto r = c->exec("SELECT trajectory_geojson FROM session_documents WHERE session_id = $1",
                         Params().add(id));
  return r.rows() ? r.text(0, 0) : std::string();
}

std::int64_t PgStore::count_features(std::string_view table, const std::string& session_id) const {
  if (std::find(kFeatureTables.begin(), kFeatureTables.end(), table) == kFeatureTables.end())
    throw StoreError("count_features: '" + std::string(table.substr(0, 80)) +
                     "' is not a feature table (steps, trajectories, gnss_fixes, control_points)");
  auto c = pool_.acquire();
  std::string sql = "SELECT count(*) FROM " + std::string(table);
  Params p;
  if (!session_id.empty()) sql += " WHERE session_id = " + p.put(session_id);
  return c->exec(sql, p).integer(0, 0);
}

}  // namespace traverse::db
