// The SQLite store: the job queue and Sensor Logger push sessions.
#include <filesystem>

#include "db/gpkg_contents.hpp"
#include "db/iso_time.hpp"
#include "db/session_rows.hpp"
#include "db/sqlite_store.hpp"

namespace traverse::db {

std::optional<Job> SqliteStore::claim_job() {
  Write tx(*this);
  Job job;
  {
    sqlite::Statement st(writer_,
                         "SELECT id, session_id, kind, attempts FROM jobs "
                         "WHERE status = 'queued' ORDER BY id LIMIT 1");
    if (!st.step()) return std::nullopt;
    job.id = st.integer(0);
    job.session_id = st.text(1);
    // Both kinds are reconstructed alike: a word only another version writes reads as the first.
    job.kind = job_kind_from(st.text(2)).value_or(JobKind::reconstruct);
    job.attempts = static_cast<int>(st.integer(3)) + 1;
  }
  const auto now = now_iso();
  sqlite::Statement up(writer_,
                       "UPDATE jobs SET status = 'processing', attempts = ?, started_at = ? "
                       "WHERE id = ?");
  up.bind(job.attempts).bind(now).bind(job.id).run();
  sqlite::Statement s(writer_,
                      "UPDATE sessions SET status = 'processing', updated_at = ? WHERE id = ?");
  s.bind(now).bind(job.session_id).run();
  touch_contents(writer_, "jobs");
  touch_contents(writer_, "sessions");
  tx.commit();
  return job;
}

namespace {

// Throws unless `job` is still the processing job it was when claimed (its session may have been
// deleted meanwhile).
void check_processing(sqlite::Connection& c, const Job& job) {
  sqlite::Statement st(c, "SELECT session_id, status FROM jobs WHERE id = ?");
  st.bind(job.id);
  if (!st.step())
    throw StoreError("job " + std::to_string(job.id) + " no longer exists (session " +
                     job.session_id + " deleted?)");
  if (st.text(0) != job.session_id)
    throw StoreError("job " + std::to_string(job.id) + " belongs to session " + st.text(0) +
                     ", not " + job.session_id);
  if (st.text(1) != "processing")
    throw StoreError("job " + std::to_string(job.id) + " is " + st.text(1) +
                     ", not processing: it cannot be finished");
}

}  // namespace

void SqliteStore::end_job(const Job& job, bool ok, const std::string& error) {
  const auto now = now_iso();
  sqlite::Statement j(writer_,
                      "UPDATE jobs SET status = ?, error = ?, finished_at = ? WHERE id = ?");
  j.bind(ok ? "done" : "failed").bind(error).bind(now).bind(job.id).run();
  // A reprocess queued while this job ran keeps the session waiting for that one.
  sqlite::Statement s(writer_,
                      "UPDATE sessions SET status = CASE "
                      "WHEN EXISTS (SELECT 1 FROM jobs WHERE session_id = ?1 AND id <> ?2 "
                      "AND status = 'processing') THEN 'processing' "
                      "WHEN EXISTS (SELECT 1 FROM jobs WHERE session_id = ?1 AND id <> ?2 "
                      "AND status = 'queued') THEN 'queued' ELSE ?3 END, "
                      "error = ?4, updated_at = ?5 WHERE id = ?1");
  s.bind(job.session_id).bind(job.id).bind(ok ? "done" : "failed").bind(error).bind(now).run();
  touch_contents(writer_, "jobs");
  touch_contents(writer_, "sessions");
}

void SqliteStore::finish_job(const Job& job, const SessionResult& result) {
  Write tx(*this);
  check_processing(writer_, job);
  write_result(job.session_id, result);
  if (result.learnt_subject) write_subject(*result.learnt_subject);
  end_job(job, true, "");
  tx.commit();
}

void SqliteStore::fail_job(const Job& job, const std::string& error) {
  Write tx(*this);
  check_processing(writer_, job);
  end_job(job, false, error.empty() ? "failed (no reason given)" : error);
  tx.commit();
}

void SqliteStore::requeue_job(const Job& job, const std::string& why) {
  Write tx(*this);
  check_processing(writer_, job);
  sqlite::Statement j(writer_, "UPDATE jobs SET status = 'queued', started_at = NULL WHERE id = ?");
  j.bind(job.id).run();
  sqlite::Statement s(writer_,
                      "UPDATE sessions SET status = CASE "
                      "WHEN EXISTS (SELECT 1 FROM jobs WHERE session_id = ?1 AND id <> ?2 "
                      "AND status = 'processing') THEN 'processing' ELSE 'queued' END, "
                      "error = ?3, updated_at = ?4 WHERE id = ?1");
  s.bind(job.session_id).bind(job.id).bind(why).bind(now_iso()).run();
  touch_contents(writer_, "jobs");
  touch_contents(writer_, "sessions");
  tx.commit();
}

int SqliteStore::recover_jobs() {
  Write tx(*this);
  const auto now = now_iso();
  sqlite::Statement s(writer_,
                      "UPDATE sessions SET status = 'queued', updated_at = ? WHERE id IN "
                      "(SELECT session_id FROM jobs WHERE status = 'processing')");
  s.bind(now).run();
  sqlite::Statement j(writer_,
                      "UPDATE jobs SET status = 'queued', started_at = NULL "
                      "WHERE status = 'processing'");
  j.run();
  const int n = writer_.changes();
  if (n > 0) touch_contents(writer_, "jobs"), touch_contents(writer_, "sessions");
  tx.commit();
  return n;
}

JobCounts SqliteStore::job_counts() const {
  auto c = readers_.acquire();
  sqlite::Statement st(*c, "SELECT status, count(*) FROM jobs GROUP BY status");
  JobCounts n;
  while (st.step()) n.add(st.text(0), static_cast<int>(st.integer(1)));
  return n;
}

bool SqliteStore::add_push_message(const std::string& session_id, const PushMessage& m) {
  Write tx(*this);
  {
    sqlite::Statement st(writer_, "SELECT 1 FROM sessions WHERE id = ?");
    st.bind(session_id);
    if (!st.step()) throw StoreError("push message for unknown session " + session_id);
  }
  if (!raw_.contains(m.raw.sha256))
    throw StoreError("raw push message " + m.raw.sha256 + " is not in the raw store");
  const auto now = now_iso();
  sqlite::Statement ins(writer_,
                        "INSERT OR IGNORE INTO push_messages "
                        "(session_id, message_id, raw_sha256, raw_bytes, received_at) "
                        "VALUES (?, ?, ?, ?, ?)");
  ins.bind(session_id).bind(m.message_id).bind(m.raw.sha256).bind(m.raw.bytes).bind(now).run();
  if (writer_.changes() == 0) return false;  // a repeat of a message already kept
  sqlite::Statement up(writer_, "UPDATE sessions SET last_message_at = ? WHERE id = ?");
  up.bind(now).bind(session_id).run();
  touch_contents(writer_, "push_messages");
  tx.commit();
  return true;
}

std::vector<PushMessage> SqliteStore::push_messages(const std::string& session_id) const {
  auto c = readers_.acquire();
  sqlite::Statement st(*c,
                       "SELECT message_id, raw_sha256, raw_bytes FROM push_messages "
                       "WHERE session_id = ? ORDER BY message_id");
  st.bind(session_id);
  std::vector<PushMessage> out;
  while (st.step()) out.push_back({st.integer(0), {st.text(1), st.integer(2)}});
  return out;
}

std::optional<SessionRecord> SqliteStore::live_session(const std::string& device_id,
                                                       const std::string& client_session_id,
                                                       const std::string& token_id) const {
  if (client_session_id.empty()) return std::nullopt;
  auto c = readers_.acquire();
  // Whatever its status now: the caller sees from it whether the push was already closed.
  // Unscoped, several tokens may have used one (device, sessionId): the live one first.
  sqlite::Statement st(*c, std::string("SELECT ") + kSessionColumns +
                               " FROM sessions WHERE device_id = ? AND client_id = ?" +
                               (token_id.empty() ? "" : " AND token_id = ?") +
                               " ORDER BY status = 'live' DESC, created_at, id LIMIT 1");
  st.bind(device_id).bind(client_session_id);
  if (!token_id.empty()) st.bind(token_id);
  if (!st.step()) return std::nullopt;
  return read_session(st);
}

bool SqliteStore::close_push(const std::string& session_id) {
  Write tx(*this);
  const auto now = now_iso();
  sqlite::Statement up(writer_,
                       "UPDATE sessions SET status = 'queued', updated_at = ? "
                       "WHERE id = ? AND status = 'live'");
  up.bind(now).bind(session_id).run();
  if (writer_.changes() == 0) return false;  // no such session, or already closed
  sqlite::Statement job(writer_,
                        "INSERT INTO jobs (session_id, kind, status, created_at) "
                        "VALUES (?, ?, 'queued', ?)");
  job.bind(session_id).bind(to_string(JobKind::finish)).bind(now).run();
  touch_contents(writer_, "sessions");
  touch_contents(writer_, "jobs");
  tx.commit();
  return true;
}

std::vector<std::string> SqliteStore::idle_live_sessions(double idle_s) const {
  // ISO timestamps of one format compare as text.
  const auto cutoff = iso_utc(now_unix() - idle_s);
  auto c = readers_.acquire();
  sqlite::Statement st(*c,
                       "SELECT id FROM sessions WHERE status = 'live' AND "
                       "COALESCE(last_message_at, created_at) < ? ORDER BY created_at");
  st.bind(cutoff);
  std::vector<std::string> out;
  while (st.step()) out.push_back(st.text(0));
  return out;
}

}  // namespace traverse::db
