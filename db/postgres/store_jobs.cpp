// The PostgreSQL store: the job queue (claimed FOR UPDATE SKIP LOCKED, held by a lease this
// process renews) and Sensor Logger push sessions.
#include <chrono>

#include "db/postgres/schema.hpp"
#include "db/postgres/session_rows.hpp"
#include "db/postgres/store.hpp"

namespace traverse::db {
namespace {

using pg::Params;

// Throws unless `job` is still the processing job this process claimed: its session may have
// been deleted meanwhile, or its lease run out and another instance claimed it again (then
// `attempts` moved on, and this run's result must not be stored: the job finishes once).
void check_processing(pg::Connection& c, const Job& job) {
  const auto r = c.exec("SELECT session_id, status, attempts FROM jobs WHERE id = $1 FOR UPDATE",
                        Params().add(job.id));
  const std::string id = std::to_string(job.id);
  if (!r.rows())
    throw StoreError("job " + id + " no longer exists (session " + job.session_id + " deleted?)");
  if (r.text(0, 0) != job.session_id)
    throw StoreError("job " + id + " belongs to session " + r.text(0, 0) + ", not " +
                     job.session_id);
  if (r.view(0, 1) != "processing")
    throw StoreError("job " + id + " is " + r.text(0, 1) +
                     ", not processing: it cannot be finished");
  if (r.integer(0, 2) != job.attempts)
    throw StoreError("job " + id + " was claimed again (attempt " + r.text(0, 2) + ", not " +
                     std::to_string(job.attempts) +
                     ") after its lease ran out: this run's result is not stored");
}

}  // namespace

std::optional<Job> PgStore::claim_job() {
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  // Queued jobs, and jobs whose process stopped renewing their lease (it died).
  const auto r = c->exec(
      "SELECT id, session_id, kind, attempts FROM jobs WHERE status IN ('queued', 'processing') "
      "AND (status = 'queued' OR lease_until < now()) ORDER BY id LIMIT 1 FOR UPDATE SKIP LOCKED");
  if (!r.rows()) return std::nullopt;
  Job job;
  job.id = r.integer(0, 0);
  job.session_id = r.text(0, 1);
  job.kind = job_kind_from(r.view(0, 2)).value_or(JobKind::reconstruct);
  job.attempts = static_cast<int>(r.integer(0, 3)) + 1;
  c->exec(
      "UPDATE jobs SET status = 'processing', attempts = $1, started_at = now(), "
      "lease_until = now() + make_interval(secs => $2) WHERE id = $3",
      Params().add(job.attempts).add(options_.job_lease_s).add(job.id));
  c->exec(
      "UPDATE sessions SET status = 'processing', updated_at = date_trunc('milliseconds', now()) "
      "WHERE id = $1",
      Params().add(job.session_id));
  pg::bump_generation(*c);
  tx.commit();
  std::lock_guard lock(held_mu_);
  held_.insert(job.id);
  return job;
}

void PgStore::end_job(pg::Connection& c, const Job& job, bool ok, const std::string& error) {
  const char* status = ok ? "done" : "failed";
  c.exec(
      "UPDATE jobs SET status = $1, error = $2, finished_at = now(), lease_until = NULL "
      "WHERE id = $3",
      Params().add(status).add(error).add(job.id));
  // A reprocess queued while this job ran keeps the session waiting for that one.
  c.exec(
      "UPDATE sessions SET status = CASE "
      "WHEN EXISTS (SELECT 1 FROM jobs WHERE session_id = $1 AND id <> $2 "
      "AND status = 'processing') THEN 'processing' "
      "WHEN EXISTS (SELECT 1 FROM jobs WHERE session_id = $1 AND id <> $2 "
      "AND status = 'queued') THEN 'queued' ELSE $3 END, "
      "error = $4, updated_at = date_trunc('milliseconds', now()) WHERE id = $1",
      Params().add(job.session_id).add(job.id).add(status).add(error));
}

void PgStore::finish_job(const Job& job, const SessionResult& result) {
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  check_processing(*c, job);
  write_result(*c, job.session_id, result);
  if (result.learnt_subject) write_subject(*c, *result.learnt_subject);
  end_job(*c, job, true, "");
  pg::bump_generation(*c);
  tx.commit();
  std::lock_guard lock(held_mu_);
  held_.erase(job.id);
}

void PgStore::fail_job(const Job& job, const std::string& error) {
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  check_processing(*c, job);
  end_job(*c, job, false, error.empty() ? "failed (no reason given)" : error);
  pg::bump_generation(*c);
  tx.commit();
  std::lock_guard lock(held_mu_);
  held_.erase(job.id);
}

void PgStore::requeue_job(const Job& job, const std::string& why) {
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  check_processing(*c, job);
  c->exec("UPDATE jobs SET status = 'queued', started_at = NULL, lease_until = NULL WHERE id = $1",
          Params().add(job.id));
  c->exec(
      "UPDATE sessions SET status = CASE "
      "WHEN EXISTS (SELECT 1 FROM jobs WHERE session_id = $1 AND id <> $2 "
      "AND status = 'processing') THEN 'processing' ELSE 'queued' END, "
      "error = $3, updated_at = date_trunc('milliseconds', now()) WHERE id = $1",
      Params().add(job.session_id).add(job.id).add(why));
  pg::bump_generation(*c);
  tx.commit();
  std::lock_guard lock(held_mu_);
  held_.erase(job.id);
}

int PgStore::recover_jobs() {
  // Only jobs whose lease ran out: the others are another living instance's.
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  const auto r = c->exec(
      "UPDATE jobs SET status = 'queued', started_at = NULL, lease_until = NULL "
      "WHERE status = 'processing' AND (lease_until IS NULL OR lease_until < now()) "
      "RETURNING session_id");
  if (r.rows() == 0) return 0;
  c->exec(
      "UPDATE sessions SET status = 'queued', updated_at = date_trunc('milliseconds', now()) "
      "WHERE id IN (SELECT session_id FROM jobs WHERE status = 'queued') AND status = 'processing' "
      "AND NOT EXISTS (SELECT 1 FROM jobs j WHERE j.session_id = sessions.id AND "
      "j.status = 'processing')");
  pg::bump_generation(*c);
  tx.commit();
  return r.rows();
}

JobCounts PgStore::job_counts() const {
  auto c = pool_.acquire();
  const auto r = c->exec("SELECT status, count(*) FROM jobs GROUP BY status");
  JobCounts n;
  for (int i = 0; i < r.rows(); ++i) n.add(r.view(i, 0), static_cast<int>(r.integer(i, 1)));
  return n;
}

void PgStore::renew_leases() {
  const auto every = std::chrono::duration<double>(options_.job_lease_s / 3);
  std::unique_lock lock(held_mu_);
  while (!stopping_) {
    held_cv_.wait_for(lock, every, [&] { return stopping_; });
    if (stopping_ || held_.empty()) continue;
    std::string ids = "{";
    for (const auto id : held_) ids += (ids.size() > 1 ? "," : "") + std::to_string(id);
    ids += "}";
    lock.unlock();
    try {
      auto c = pool_.acquire();
      c->exec(
          "UPDATE jobs SET lease_until = now() + make_interval(secs => $1) "
          "WHERE id = ANY($2::bigint[]) AND status = 'processing'",
          Params().add(options_.job_lease_s).add(ids));
    } catch (const StoreError&) {
      // The database is unreachable for now: the next round tries again. Should the lease
      // run out meanwhile, another instance runs the job and this one's result is refused.
    }
    lock.lock();
  }
}

bool PgStore::add_push_message(const std::string& session_id, const PushMessage& m) {
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  if (!c->exec("SELECT 1 FROM sessions WHERE id = $1", Params().add(session_id)).rows())
    throw StoreError("push message for unknown session " + session_id);
  if (!c->exec("SELECT 1 FROM raw_uploads WHERE sha256 = $1", Params().add(m.raw.sha256)).rows())
    throw StoreError("raw push message " + m.raw.sha256 + " is not in the raw store");
  const auto ins = c->exec(
      "INSERT INTO push_messages (session_id, message_id, raw_sha256, raw_bytes, received_at) "
      "VALUES ($1, $2, $3, $4, now()) ON CONFLICT (session_id, message_id) DO NOTHING",
      Params().add(session_id).add(m.message_id).add(m.raw.sha256).add(m.raw.bytes));
  if (ins.affected() == 0) return false;  // a repeat of a message already kept
  c->exec("UPDATE sessions SET last_message_at = now() WHERE id = $1", Params().add(session_id));
  pg::bump_generation(*c);
  tx.commit();
  return true;
}

std::vector<PushMessage> PgStore::push_messages(const std::string& session_id) const {
  auto c = pool_.acquire();
  const auto r = c->exec(
      "SELECT message_id, raw_sha256, raw_bytes FROM push_messages WHERE session_id = $1 "
      "ORDER BY message_id",
      Params().add(session_id));
  std::vector<PushMessage> out;
  for (int i = 0; i < r.rows(); ++i)
    out.push_back({r.integer(i, 0), {r.text(i, 1), r.integer(i, 2)}});
  return out;
}

std::optional<SessionRecord> PgStore::live_session(const std::string& device_id,
                                                   const std::string& client_session_id,
                                                   const std::string& token_id) const {
  if (client_session_id.empty()) return std::nullopt;
  auto c = pool_.acquire();
  Params p;
  std::string sql = std::string("SELECT ") + pg::kSessionColumns +
                    " FROM sessions WHERE device_id = " + p.put(device_id) +
                    " AND client_id = " + p.put(client_session_id);
  if (!token_id.empty()) sql += " AND token_id = " + p.put(token_id);
  const auto r = c->exec(sql + " ORDER BY status = 'live' DESC, created_at, id LIMIT 1", p);
  if (!r.rows()) return std::nullopt;
  return pg::read_session(r, 0);
}

bool PgStore::close_push(const std::string& session_id) {
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  const auto up = c->exec(
      "UPDATE sessions SET status = 'queued', updated_at = date_trunc('milliseconds', now()) "
      "WHERE id = $1 AND status = 'live'",
      Params().add(session_id));
  if (up.affected() == 0) return false;  // no such session, or already closed (by any instance)
  c->exec(
      "INSERT INTO jobs (session_id, kind, status, created_at) VALUES ($1, $2, 'queued', now())",
      Params().add(session_id).add(to_string(JobKind::finish)));
  pg::bump_generation(*c);
  tx.commit();
  return true;
}

std::vector<std::string> PgStore::idle_live_sessions(double idle_s) const {
  auto c = pool_.acquire();
  const auto r = c->exec(
      "SELECT id FROM sessions WHERE status = 'live' AND "
      "COALESCE(last_message_at, created_at) < now() - make_interval(secs => $1) "
      "ORDER BY created_at",
      Params().add(idle_s));
  std::vector<std::string> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(r.text(i, 0));
  return out;
}

void PgStore::store_partial(const std::string& session_id, const SessionResult& partial) {
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  write_result(*c, session_id, partial);
  pg::bump_generation(*c);
  tx.commit();
}

}  // namespace traverse::db
