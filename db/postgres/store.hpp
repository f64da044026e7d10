#pragma once
// The PostgreSQL/PostGIS backend of every facet of Store, for deployments that outgrow one
// machine: several `traverse serve` instances share one database, and any of them can take any
// request. The same tables as the GeoPackage (schema.hpp), the raw uploads in the database too
// (raw_uploads, bytea), so that nothing of a session lives on one instance's disk.
//
// Threads and processes: every call takes a connection from a pool and runs as one transaction;
// PostgreSQL's row locks serialise what must be (a job is claimed FOR UPDATE SKIP LOCKED, the
// same upload racing to two instances makes one session). A claimed job holds a lease that this
// process renews while it runs; when the process dies, the lease runs out and another instance
// claims the job again.
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "db/postgres/connection.hpp"
#include "db/postgres/feature_reader.hpp"
#include "db/store.hpp"

namespace traverse::db {

struct PgStoreOptions {
  // Connections per instance: the server's request threads and workers share them. Eight
  // instances of 16 stay under PostgreSQL's default max_connections (100) with room for psql.
  int connections = 16;
  // A claimed job is another instance's to take this long after its process last renewed the
  // lease (every third of it). Long enough for a stalled but living process (a GC-free C++
  // process stalls for I/O, not seconds), short enough that a crashed instance's uploads wait
  // less than a minute.
  double job_lease_s = 30;
};

std::unique_ptr<Store> open_postgres_store(const std::string& uri,
                                           const PgStoreOptions& options = {});

class PgStore final : public Store {
 public:
  PgStore(const std::string& uri, const PgStoreOptions& options);
  ~PgStore() override;

  // RawStore
  RawRef put_raw(std::string_view bytes) override;
  std::string read_raw(const std::string& sha256) const override;
  void drop_raw_if_unreferenced(const std::string& sha256) override;
  int drop_unreferenced_raw() override;

  // Catalogue
  CreateResult create_session(const NewSession& s) override;
  std::optional<SessionRecord> session(const std::string& id) const override;
  SessionPage sessions(const SessionQuery& q) const override;
  bool delete_session(const std::string& id) override;
  bool reprocess(const std::string& id, const std::string& params_json) override;
  std::string trajectory_geojson(const std::string& id) const override;
  std::int64_t count_features(std::string_view table, const std::string& session_id) const override;

  // JobQueue
  std::optional<Job> claim_job() override;
  void finish_job(const Job& job, const SessionResult& result) override;
  void fail_job(const Job& job, const std::string& error) override;
  void requeue_job(const Job& job, const std::string& why) override;
  int recover_jobs() override;
  JobCounts job_counts() const override;

  // Catalogue: push sessions
  bool add_push_message(const std::string& session_id, const PushMessage& m) override;
  std::vector<PushMessage> push_messages(const std::string& session_id) const override;
  std::optional<SessionRecord> live_session(const std::string& device_id,
                                            const std::string& client_session_id,
                                            const std::string& token_id) const override;
  bool close_push(const std::string& session_id) override;
  std::vector<std::string> idle_live_sessions(double idle_s) const override;
  void store_partial(const std::string& session_id, const SessionResult& partial) override;

  // Accounts
  std::optional<SubjectRecord> subject(const std::string& id) const override;
  void put_subject(const SubjectRecord& s) override;
  void touch_device(const DeviceRecord& d) override;
  std::optional<DeviceRecord> device(const std::string& id) const override;

  TokenRecord create_token(const std::string& token, const std::string& name, Role role) override;
  std::optional<TokenRecord> find_token(const std::string& token) const override;
  std::vector<TokenRecord> tokens() const override;
  bool revoke_token(const std::string& id_or_name) override;
  int count_tokens(Role role) const override;

  const FeatureReader& features() const override { return features_; }

 private:
  PgStoreOptions options_;
  mutable pg::Pool pool_;
  PgFeatureReader features_;

  // Deletes the session's features and writes these, with its summary columns, extents and
  // trajectory document; inside the caller's transaction.
  void write_result(pg::Connection& c, const std::string& session_id, const SessionResult& r);
  void write_subject(pg::Connection& c, const SubjectRecord& s);
  void end_job(pg::Connection& c, const Job& job, bool ok, const std::string& error);

  // The leases of the jobs this process holds, renewed by `renewer_` every third of a lease.
  void renew_leases();
  std::mutex held_mu_;
  std::condition_variable held_cv_;
  std::set<std::int64_t> held_;
  bool stopping_ = false;
  std::thread renewer_;
};

}  // namespace traverse::db
