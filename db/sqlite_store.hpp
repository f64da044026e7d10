#pragma once
// The SQLite backend of every facet of Store: DIR/traverse.gpkg (a GeoPackage any GIS opens) and
// DIR/raw/. One class, its facets in a file each: sqlite_store.cpp (opening, raw store,
// catalogue), sqlite_store_jobs.cpp (job queue, push sessions), sqlite_store_results.cpp,
// sqlite_store_accounts.cpp; the feature reader is SqliteFeatureReader.
//
// Threads: one writer connection behind a mutex, every write one BEGIN IMMEDIATE transaction;
// reads go to a small pool of reader connections (WAL: they see the last commit and never wait
// for the writer). Several processes may open the same directory (the CLI while the server runs):
// SQLite's file locks and the busy timeout serialise their writes.
#include <memory>
#include <mutex>
#include <string>

#include "db/raw_directory.hpp"
#include "db/read_pool.hpp"
#include "db/sqlite_connection.hpp"
#include "db/sqlite_feature_reader.hpp"
#include "db/store.hpp"

namespace traverse::db {

struct SqliteStoreOptions {
  int read_connections = 32;  // at most, opened as concurrent readers need them
  int busy_timeout_ms = 10000;
};

std::unique_ptr<Store> open_sqlite_store(const std::string& data_dir,
                                         const SqliteStoreOptions& options);
std::string geopackage_path(const std::string& data_dir);  // DIR/traverse.gpkg

class SqliteStore final : public Store {
 public:
  SqliteStore(const std::string& data_dir, const SqliteStoreOptions& options);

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

  const FeatureReader& features() const override { return feature_reader_; }

 private:
  RawDirectory raw_;
  mutable std::mutex write_mutex_;  // guards writer_
  sqlite::Connection writer_;
  // One write: the write lock, then one transaction on writer_, rolled back unless committed.
  struct Write {
    explicit Write(SqliteStore& store) : lock(store.write_mutex_), tx(store.writer_) {}
    void commit() { tx.commit(); }
    std::lock_guard<std::mutex> lock;
    sqlite::WriteTransaction tx;
  };
  mutable ReadPool readers_;  // declared after writer_: closed first
  SqliteFeatureReader feature_reader_{readers_};

  // Deletes the session's features and writes these (result or partial), with the session's
  // summary columns and trajectory document; inside the caller's transaction.
  void write_result(const std::string& session_id, const SessionResult& r);
  // Inserts or replaces the subject; inside the caller's transaction.
  void write_subject(const SubjectRecord& s);
  // Session status once a job ends: processing or queued while another job of it is pending.
  void end_job(const Job& job, bool ok, const std::string& error);
};

}  // namespace traverse::db
