#pragma once
// Sensor Logger HTTP Push sessions while they are live: every message is kept raw (durable
// before the answer), de-duplicated by messageId, and fed in time order to a real-time engine,
// whose steps so far are stored as the session's live trajectory. Finishing a session (the
// /finish request or an idle timeout) queues the post-processing job, which assembles every
// message again (assemble()).
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "db/store.hpp"
#include "engine/session.hpp"
#include "server/http/http.hpp"

namespace traverse::server {

class WorkerPool;

class LivePush {
 public:
  LivePush(db::Store& store, std::function<void(const std::string&)> log);
  ~LivePush();
  void set_workers(WorkerPool* workers) { workers_ = workers; }

  // One push message (the request body), to the live session of the message's device and
  // sessionId among the scope's (upload_scope). Answers {"session_id": …}.
  Response message(const Request& r, const std::string& device_hint, const std::string& scope);
  // Closes a live session by its client session id (Sensor Logger's sessionId) or server id,
  // among the scope's sessions: another device's is 404, as if it did not exist.
  Response finish(const std::string& id, const std::string& scope);
  // Finishes the sessions idle for idle_s (in the store: on any instance), and drops the
  // engines of sessions no longer live.
  void finish_idle(double idle_s);
  int live_count() const;

  // The whole session from its stored messages (for the post-processing job).
  engine::Session assemble(const std::string& session_id) const;

 private:
  struct Live;
  // The live server session a recording's first message creates (`session`), or the refusal
  // when it was finished meanwhile.
  std::optional<Response> open_session(const std::string& client_id, const std::string& device,
                                       const std::string& scope, const db::RawRef& raw,
                                       db::SessionRecord& session);
  // The session's engine in memory; `fresh` when this message is the first since it was made.
  struct LiveSlot {
    std::shared_ptr<Live> live;
    bool fresh = false;
  };
  LiveSlot live_for(const std::string& id, const std::string& scope);
  // Ends the session live and queues its job; false when it was not live any more (another
  // request or instance finished it first). Its engine is dropped either way.
  bool close(const std::string& session_id);
  void forget(const std::string& session_id);  // drops its engine from memory
  // Every live session holds a real-time engine in memory, so their number is bounded: a
  // device token may have a few open (a phone records one walk at a time; the others are
  // recordings not yet idle), and all tokens together kMaxLive. nullopt when one more fits.
  static constexpr std::size_t kMaxLivePerToken = 4;
  static constexpr std::size_t kMaxLive = 512;
  std::optional<Response> over_live_limits(const std::string& scope) const;

  db::Store& store_;
  std::function<void(const std::string&)> log_;
  WorkerPool* workers_ = nullptr;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<Live>> live_;  // by server session id
};

}  // namespace traverse::server
