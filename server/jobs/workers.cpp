#include "server/jobs/workers.hpp"

#include <malloc.h>

#include <chrono>
#include <cstdio>

#include "engine/validation.hpp"
#include "geo/start_position.hpp"
#include "server/jobs/building_walls.hpp"
#include "server/jobs/reconstruction_job.hpp"

namespace traverse::server {
namespace {

// How long the workers wait after a job found the disk full: long enough not to spin, short
// enough that queued sessions move soon after space is freed.
constexpr auto kStorageFullPause = std::chrono::seconds(10);
constexpr const char* kWaitingForStorage =
    "waiting for storage (the server's disk is full; the job runs again once space is freed)";

}  // namespace

WorkerPool::WorkerPool(db::Store& store, Metrics& metrics, int workers, Log log, PushAssembly push)
    : store_(store), metrics_(metrics), log_(std::move(log)), push_(std::move(push)) {
  max_handed_ = static_cast<std::size_t>(std::max(1, workers));
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this, i] { loop(i); });
}

WorkerPool::~WorkerPool() {
  stop();
}

void WorkerPool::notify() {
  {
    std::lock_guard lock(mu_);
    ++wakeups_;
  }
  cv_.notify_all();
}

void WorkerPool::hand_over(const std::string& session_id,
                           std::shared_ptr<engine::Session> session) {
  std::lock_guard lock(mu_);
  handed_.emplace_back(session_id, std::move(session));
  while (handed_.size() > max_handed_) handed_.erase(handed_.begin());
}

void WorkerPool::stop() {
  {
    std::lock_guard lock(mu_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
  threads_.clear();
}

void WorkerPool::loop(int worker) {
  for (;;) {
    long seen;
    {
      std::unique_lock lock(mu_);
      // A full disk: wait for the pause to end (or the stop) before claiming anything.
      while (!stopping_ && std::chrono::steady_clock::now() < paused_until_)
        cv_.wait_until(lock, paused_until_);
      if (stopping_) return;
      seen = wakeups_;
    }
    if (!requeue_stranded(worker)) continue;  // still no room: paused again
    std::optional<db::Job> job;
    try {
      job = store_.claim_job();
      std::lock_guard lock(mu_);
      storage_full_ = false;
    } catch (const db::StorageFull& e) {
      // Even taking a job is a write. Wait as after a job that could not be stored, and say
      // so once rather than at every try.
      if (pause_for_storage())
        log_("worker " + std::to_string(worker) + ": cannot claim a job: " + e.what() +
             " (the workers try again every " + std::to_string(kStorageFullPause.count()) +
             " s until space is freed)");
      continue;
    } catch (const std::exception& e) {
      log_("worker " + std::to_string(worker) + ": cannot claim a job: " + e.what());
    }
    if (job) {
      process(*job, worker);
      continue;
    }
    // Nothing queued: sleep until notified (or a second, for jobs queued by another process).
    std::unique_lock lock(mu_);
    cv_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_ || wakeups_ != seen; });
  }
}

bool WorkerPool::pause_for_storage() {
  std::lock_guard lock(mu_);
  paused_until_ = std::chrono::steady_clock::now() + kStorageFullPause;
  const bool first = !storage_full_;
  storage_full_ = true;
  return first;
}

bool WorkerPool::requeue_stranded(int worker) {
  std::vector<db::Job> jobs;
  {
    std::lock_guard lock(mu_);
    jobs.swap(stranded_);
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    try {
      store_.requeue_job(jobs[i], kWaitingForStorage);
      log_("worker " + std::to_string(worker) + ": job " + std::to_string(jobs[i].id) +
           " session " + jobs[i].session_id + " back in the queue");
    } catch (const db::StorageFull&) {
      {
        std::lock_guard lock(mu_);
        stranded_.insert(stranded_.end(), jobs.begin() + static_cast<std::ptrdiff_t>(i),
                         jobs.end());
      }
      pause_for_storage();
      return false;
    } catch (const std::exception& e) {
      // Deleted meanwhile, or finished by another process: nothing left to put back.
      log_("worker " + std::to_string(worker) + ": job " + std::to_string(jobs[i].id) +
           " not put back in the queue: " + e.what());
    }
  }
  return true;
}

// What became of a job, for the metrics and the log.
struct WorkerPool::Outcome {
  std::string failure;    // empty: done
  bool requeued = false;  // back in the queue (a full disk): not counted as a job
  bool stranded = false;  // kept in stranded_ until its requeue can be stored
  int steps = 0;
};

void WorkerPool::process(const db::Job& job, int worker) {
  const auto t0 = std::chrono::steady_clock::now();
  Outcome outcome;
  try {
    const auto steps = reconstruct(job);
    if (!steps) return;  // deleted meanwhile: its job went with it
    outcome.steps = *steps;
  } catch (const db::StorageFull& e) {
    outcome = requeue_for_storage(job, worker, e);
  } catch (const std::exception& e) {
    outcome.failure = e.what();
    try {
      store_.fail_job(job, outcome.failure);
    } catch (const std::exception& e2) {
      log_("worker " + std::to_string(worker) + ": cannot record the failure of job " +
           std::to_string(job.id) + ": " + e2.what());
    }
  }
  // Give the pages of an hour's samples back to the system between jobs.
  malloc_trim(0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!outcome.requeued) metrics_.job(outcome.failure.empty(), s);
  log_outcome(job, worker, outcome, s);
}

std::optional<int> WorkerPool::reconstruct(const db::Job& job) {
  const auto record = store_.session(job.session_id);
  if (!record) return std::nullopt;
  std::string perr;
  const auto params = parse_params(record->params_json, perr);
  if (!params) throw std::invalid_argument(perr);
  engine::Session session = session_of(job, *record);
  const std::string subject_id =
      !record->subject_id.empty() ? record->subject_id : session.subject.id;
  if (session.subject.id.empty()) session.subject.id = subject_id;
  const auto subject = subject_id.empty() ? std::nullopt : store_.subject(subject_id);
  std::optional<db::SubjectRecord> learnt;
  engine::WallEvidence walls;
  if (params->learn_walls && !params->grid_azimuth_deg)
    if (const auto at = geo::start_position(session, kBuildingStartAccuracyM))
      walls = walls_near(store_, at->lat_deg, at->lon_deg, job.session_id);
  db::SessionResult result =
      reconstruct_session(std::move(session), *params, subject, &learnt, walls);
  const int steps = static_cast<int>(result.steps.size());
  if (learnt && !learnt->id.empty()) result.learnt_subject = std::move(learnt);
  store_.finish_job(job, result);
  return steps;
}

std::shared_ptr<engine::Session> WorkerPool::take_handed(const std::string& session_id) {
  std::lock_guard lock(mu_);
  for (auto it = handed_.begin(); it != handed_.end(); ++it)
    if (it->first == session_id) {
      std::shared_ptr<engine::Session> handed = std::move(it->second);
      handed_.erase(it);
      return handed;
    }
  return nullptr;
}

engine::Session WorkerPool::session_of(const db::Job& job, const db::SessionRecord& record) {
  std::shared_ptr<engine::Session> handed = take_handed(job.session_id);
  if (handed && job.attempts <= 1) return std::move(*handed);  // only this worker holds it now
  if (record.format == "sensorlogger-push") {
    // Each message was checked when it came; the session they make is checked here, as an
    // upload is before its 201.
    engine::Session session = push_(job.session_id);
    const engine::ValidationReport report = validate(session);
    if (!report.usable()) throw std::invalid_argument(report.first_error());
    return session;
  }
  const std::string raw = store_.read_raw(record.raw.sha256);
  InputError error;
  auto parsed = parse_upload(raw, record.format, error);
  if (!parsed) throw std::invalid_argument(error.detail);
  return std::move(parsed->session);
}

// Not the session's fault: it goes back to the queue, and no worker claims a job until the
// pause is over, so the log is not flooded while the disk stays full.
WorkerPool::Outcome WorkerPool::requeue_for_storage(const db::Job& job, int worker,
                                                    const db::StorageFull& e) {
  Outcome outcome;
  outcome.failure = e.what();
  pause_for_storage();
  const std::string why = kWaitingForStorage + std::string(": ") + outcome.failure;
  outcome.requeued = true;
  try {
    store_.requeue_job(job, why);
    outcome.failure = why;
  } catch (const db::StorageFull& e2) {
    // No room even to say so: the job stays processing until a worker can put it back.
    std::lock_guard lock(mu_);
    stranded_.push_back(job);
    outcome.failure = std::string("the disk is full (") + e2.what() +
                      "); it goes back in the queue once space is freed";
    outcome.stranded = true;
  } catch (const std::exception& e2) {
    outcome.requeued = false;
    log_("worker " + std::to_string(worker) + ": cannot put job " + std::to_string(job.id) +
         " back in the queue (it runs again at the next start): " + e2.what());
  }
  return outcome;
}

void WorkerPool::log_outcome(const db::Job& job, int worker, const Outcome& o, double seconds) {
  const std::string outcome = o.stranded          ? "waiting for storage"
                              : o.requeued        ? "back in the queue"
                              : o.failure.empty() ? "done, " + std::to_string(o.steps) + " steps"
                                                  : "failed";
  char line[160];
  std::snprintf(line, sizeof line, "job %lld session %s %s: %s in %.3f s (worker %d)",
                static_cast<long long>(job.id), job.session_id.c_str(),
                std::string(db::to_string(job.kind)).c_str(), outcome.c_str(), seconds, worker);
  log_(o.failure.empty() ? line : std::string(line) + ": " + o.failure);
}

}  // namespace traverse::server
