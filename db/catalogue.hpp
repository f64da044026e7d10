#pragma once
// The session catalogue: one record per upload or live push, its status as its jobs move it
// (queued → processing → done | failed), the messages of a live push, and its result.
//
// Safe from several threads at once; errors are StoreError (StorageFull for a full disk). Every
// write is one transaction: it is stored whole or not at all, and a reader sees it whole.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/raw_store.hpp"
#include "db/session_result.hpp"

namespace traverse::db {

// queued → processing → done | failed; live: a Sensor Logger push still coming in.
enum class SessionStatus { live, queued, processing, done, failed };
std::string_view to_string(SessionStatus s);
std::optional<SessionStatus> session_status_from(std::string_view s);

struct SessionRecord {
  std::string id;         // the server's id (32 hex characters)
  std::string client_id;  // the upload's own "id", may be empty
  std::string
      format;  // native, getsensordata, sensorlogger-zip, sensorlogger-json, sensorlogger-push
  std::string device_id, subject_id;  // may be empty
  RawRef raw;
  SessionStatus status = SessionStatus::queued;
  std::string error;                           // why it failed (status failed)
  std::string created_at;                      // ISO 8601 UTC, when the upload was acknowledged
  std::string updated_at;                      // last status change
  std::optional<double> start_unix, end_unix;  // UTC of the first and last step, when known
  double distance_m = 0, duration_s = 0;
  int steps = 0;
  std::optional<std::array<double, 4>> bbox;  // min lon, min lat, max lon, max lat
  std::string summary_json = "{}";  // summary, calibration, quality (a JSON object), when done
  std::string params_json = "{}";   // reconstruction parameters (subject overrides, mode, …)
  // The id of the device token that uploaded or pushed it; empty for an admin token, the CLI
  // and sessions stored before schema 3. A device token's uploads and pushes only ever match
  // its own sessions (NewSession::token_id).
  std::string token_id;
};

struct NewSession {
  std::string client_id, format, device_id, subject_id;
  RawRef raw;  // already durable (put_raw)
  std::string params_json = "{}";
  SessionStatus status = SessionStatus::queued;  // live for a push session (no job yet)
  // A device token's id: the session is that token's, and the same bytes or client id match
  // only that token's sessions (another device's upload of the same bytes is a session of its
  // own). Empty (an admin token, the CLI): matched against every session, as before schema 3.
  std::string token_id;
};
// The record a new session starts as, with a fresh id; its created_at and updated_at are the
// backend's to set.
SessionRecord new_session_record(const NewSession& s);

enum class CreateOutcome { created, existing, conflict };
struct CreateResult {
  CreateOutcome outcome = CreateOutcome::created;
  SessionRecord session;  // the new or the existing one (conflict: the one holding client_id)
};

struct SessionQuery {
  std::string device_id, subject_id;
  std::optional<SessionStatus> status;
  std::optional<double> from_unix, to_unix;   // sessions overlapping [from, to]
  std::optional<std::array<double, 4>> bbox;  // intersecting
  int limit = 50;
  std::string after;  // keyset cursor: the last id of the previous page ("" = first page)
};
struct SessionPage {
  std::vector<SessionRecord> sessions;  // newest first
  std::string next;                     // cursor for the next page, empty when this was the last
};

// Sensor Logger HTTP Push: the messages of a live session, each one kept raw.
struct PushMessage {
  std::int64_t message_id = 0;
  RawRef raw;
};

class Catalogue {
 public:
  virtual ~Catalogue() = default;

  // Sessions. create_session inserts the session and (unless live) its queued job in one
  // transaction. The same raw bytes, or the same client_id with the same bytes, give `existing`;
  // the same client_id with other bytes gives `conflict` and changes nothing. With a token_id
  // only that token's sessions are compared.
  virtual CreateResult create_session(const NewSession& s) = 0;
  virtual std::optional<SessionRecord> session(const std::string& id) const = 0;
  virtual SessionPage sessions(const SessionQuery& q) const = 0;
  // Removes the session, its features, jobs and push messages in one transaction; the raw file
  // goes too when no other session refers to it. False when there was no such session.
  virtual bool delete_session(const std::string& id) = 0;
  // Queues a new reconstruction with these parameters, the session queued with them in one
  // transaction; false when there is no such session.
  virtual bool reprocess(const std::string& id, const std::string& params_json) = 0;
  // The trajectory document stored with the result (empty when none yet).
  virtual std::string trajectory_geojson(const std::string& id) const = 0;
  // Rows of a feature table (steps, trajectories, gnss_fixes, control_points; any other name
  // throws) for a session ("" = all sessions): whether a result is stored, for checks and
  // metrics.
  virtual std::int64_t count_features(std::string_view table,
                                      const std::string& session_id) const = 0;

  // Push sessions: append one message (raw bytes already durable). False when a message with
  // this id was already there (a repeat). close_push queues the session's finish job, in the
  // transaction that ends it live.
  virtual bool add_push_message(const std::string& session_id, const PushMessage& m) = 0;
  virtual std::vector<PushMessage> push_messages(const std::string& session_id) const = 0;
  // The push session of (device, Sensor Logger sessionId), whatever its status; with a
  // token_id only that token's, with an empty one anyone's (a live one first).
  virtual std::optional<SessionRecord> live_session(const std::string& device_id,
                                                    const std::string& client_session_id,
                                                    const std::string& token_id) const = 0;
  virtual bool close_push(const std::string& session_id) = 0;
  // Live sessions whose last message is older than this many seconds.
  virtual std::vector<std::string> idle_live_sessions(double idle_s) const = 0;
  // The live position so far (real-time steps), replacing the previous partial result in one
  // transaction.
  virtual void store_partial(const std::string& session_id, const SessionResult& partial) = 0;
};

}  // namespace traverse::db
