#pragma once
// The job queue: the reconstructions the workers take one by one, each moving its session in
// the catalogue (queued → processing → done | failed). Jobs are queued by the catalogue
// (create_session, reprocess, close_push).
//
// Safe from several threads at once, and from several processes sharing the store: a job is
// claimed by one worker only. Errors are StoreError (StorageFull for a full disk).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "db/session_result.hpp"
#include "db/store_error.hpp"

namespace traverse::db {

// What queued a job: an upload or a reprocess, or a push session that closed. The workers
// reconstruct both alike; the kind is for the log.
enum class JobKind { reconstruct, finish };
std::string_view to_string(JobKind k);
std::optional<JobKind> job_kind_from(std::string_view s);

struct Job {
  std::int64_t id = 0;
  std::string session_id;
  JobKind kind = JobKind::reconstruct;
  int attempts = 0;  // including this one
};
struct JobCounts {
  int queued = 0, processing = 0, done = 0, failed = 0;
  void add(std::string_view status, int count);  // a row of "status, count(*)"
};

class JobQueue {
 public:
  virtual ~JobQueue() = default;

  // claim_job moves the oldest queued job to processing, and its session with it (nullopt when
  // none); a worker then calls finish_job or fail_job. Each is one transaction:
  // - finish_job writes the result (replacing an earlier one) and the subject it taught, and
  //   marks the session done: whoever sees the session done sees its result;
  // - fail_job marks the job and its session failed with `error`;
  // - requeue_job puts a job that could not be stored (StorageFull) back in the queue, its
  //   session queued with `why` as its error until the job runs again.
  // A session with another job pending (a reprocess) stays queued or processing for that one.
  // finish, fail and requeue throw StoreError when the job is no longer processing (its
  // session deleted meanwhile).
  virtual std::optional<Job> claim_job() = 0;
  virtual void finish_job(const Job& job, const SessionResult& result) = 0;
  virtual void fail_job(const Job& job, const std::string& error) = 0;
  virtual void requeue_job(const Job& job, const std::string& why) = 0;
  // At start-up: puts jobs left in processing by a crash back in the queue; returns how many.
  virtual int recover_jobs() = 0;
  virtual JobCounts job_counts() const = 0;
};

}  // namespace traverse::db
