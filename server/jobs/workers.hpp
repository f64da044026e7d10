#pragma once
// The pool of workers that reconstruct queued sessions (queued → processing → done | failed).
// A job's result is written in one transaction; a job interrupted by a crash is queued again at
// the next start (Store::recover_jobs).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "db/store.hpp"
#include "engine/session.hpp"
#include "server/http/metrics.hpp"

namespace traverse::server {

// How a worker gets the Session of a push session (its messages assembled); set by the push
// handler so that the workers need not know the push format.
using PushAssembly = std::function<engine::Session(const std::string& session_id)>;

class WorkerPool {
 public:
  using Log = std::function<void(const std::string&)>;
  WorkerPool(db::Store& store, Metrics& metrics, int workers, Log log, PushAssembly push);
  ~WorkerPool();
  void notify();  // a job was queued
  // The session of a job just queued, already parsed at upload: the worker that takes the job
  // uses it instead of parsing the raw bytes again. Only the newest few are kept (memory).
  void hand_over(const std::string& session_id, std::shared_ptr<engine::Session> session);
  // Lets the jobs in progress finish, then joins the workers.
  void stop();

 private:
  void loop(int worker);
  struct Outcome;
  void process(const db::Job& job, int worker);
  // The job's reconstruction, stored; its number of steps (nullopt: the session is gone).
  std::optional<int> reconstruct(const db::Job& job);
  // The job's session: as handed over at upload, assembled from its push messages, or parsed
  // from its raw bytes.
  engine::Session session_of(const db::Job& job, const db::SessionRecord& record);
  std::shared_ptr<engine::Session> take_handed(const std::string& session_id);
  Outcome requeue_for_storage(const db::Job& job, int worker, const db::StorageFull& e);
  void log_outcome(const db::Job& job, int worker, const Outcome& o, double seconds);
  // Pauses the claims after a full disk; true when the disk was not known full before.
  bool pause_for_storage();
  // Puts back the jobs whose requeue found the disk full; false (paused) while it still is.
  bool requeue_stranded(int worker);

  db::Store& store_;
  Metrics& metrics_;
  Log log_;
  PushAssembly push_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  long wakeups_ = 0;
  // After a job could not be stored for a full disk, no job is claimed before this.
  std::chrono::steady_clock::time_point paused_until_{};
  bool storage_full_ = false;  // a write found the disk full; reset by the next claim made
  // Jobs left processing because not even their requeue could be stored.
  std::vector<db::Job> stranded_;
  std::vector<std::thread> threads_;
  std::vector<std::pair<std::string, std::shared_ptr<engine::Session>>> handed_;  // oldest first
  std::size_t max_handed_ = 2;
};

}  // namespace traverse::server
