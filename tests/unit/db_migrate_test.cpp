// traverse migrate on real stores: a GeoPackage written through SqliteStore (sessions done,
// failed, queued and live with push messages; tokens, subjects, devices, raw uploads) copied into
// a fresh PostgreSQL database, then read back through the PostgreSQL store.
#include <gtest/gtest.h>

#include "db/migrate_store.hpp"
#include "db/postgres/connection.hpp"
#include "db/sha256.hpp"
#include "db/sqlite_connection.hpp"
#include "db_fixture.hpp"

namespace traverse::db::testing {
namespace {

// The first column of every row of `sql` on the database `uri`, as text ("NULL" for NULL).
std::vector<std::string> pg_query(const std::string& uri, const std::string& sql) {
  pg::Connection c(uri);
  const auto r = c.exec(sql);
  std::vector<std::string> rows;
  for (int i = 0; i < r.rows(); ++i) rows.push_back(r.is_null(i, 0) ? "NULL" : r.text(i, 0));
  return rows;
}

std::string pg_one(const std::string& uri, const std::string& sql) {
  const auto rows = pg_query(uri, sql);
  return rows.empty() ? "<no row>" : rows.front();
}

std::string record_text(const SessionRecord& s) {
  std::ostringstream o;
  o.precision(17);
  o << s.id << '|' << s.client_id << '|' << s.format << '|' << s.device_id << '|' << s.subject_id
    << '|' << s.raw.sha256 << '|' << s.raw.bytes << '|' << to_string(s.status) << '|' << s.error
    << '|' << s.created_at << '|' << s.updated_at << '|' << s.start_unix.value_or(-1) << '|'
    << s.end_unix.value_or(-1) << '|' << s.distance_m << '|' << s.duration_s << '|' << s.steps
    << '|' << s.summary_json << '|' << s.params_json << '|' << s.token_id;
  if (s.bbox)
    for (const double v : *s.bbox) o << '|' << v;
  return o.str();
}

class MigrateTest : public StoreFixture {
 protected:
  void SetUp() override {
    open(Backend::sqlite);
    std::string why;
    const auto uri = traverse::testing::fresh_pg_database(&why);
    if (!uri) GTEST_SKIP() << "PostgreSQL not available: " << why;
    target_ = *uri;
    fill_source();
  }

  // A store as a server leaves it: every kind of session, account and raw upload.
  void fill_source() {
    tokens_ = {{"tok-device-0123456789", Role::device},
               {"tok-reader-0123456789", Role::reader},
               {"tok-admin-01234567890", Role::admin}};
    for (const auto& [token, role] : tokens_)
      store_->create_token(token, std::string(to_string(role)) + "-1", role);
    store_->create_token("tok-revoked-012345678", "old-phone", Role::device);
    ASSERT_TRUE(store_->revoke_token("old-phone"));

    SubjectRecord walker;
    walker.id = "walker";
    walker.height_m = 1.78;
    walker.step_a_m = 0.31;
    walker.step_b_m_per_hz = 0.2;
    walker.sessions_learnt = 2;
    store_->put_subject(walker);
    DeviceRecord phone;
    phone.id = "dev-1";
    phone.model = "Pixel 7";
    phone.placement = "hand";
    store_->touch_device(phone);

    done_ = upload("walk one", "walk-1").session.id;
    failed_ = upload("broken walk", "walk-2").session.id;
    auto job = store_->claim_job();
    ASSERT_TRUE(job);
    store_->finish_job(*job, sample_result(7));
    job = store_->claim_job();
    ASSERT_TRUE(job);
    store_->fail_job(*job, "line 3: field 'accel' is missing");
    // A deleted session leaves a gap in the fids, and its features' fids are never given again.
    const auto gone = upload("deleted walk", "walk-3").session.id;
    job = store_->claim_job();
    ASSERT_TRUE(job);
    store_->finish_job(*job, sample_result(4, 6.6, 46.6));
    ASSERT_TRUE(store_->delete_session(gone));
    queued_ = upload("waiting walk", "walk-4").session.id;

    NewSession push;
    push.client_id = "sensorlogger-session-1";
    push.format = "sensorlogger-push";
    push.device_id = "dev-1";
    push.status = SessionStatus::live;
    push.raw = store_->put_raw("{}");
    live_ = store_->create_session(push).session.id;
    for (int m = 1; m <= 3; ++m) {
      PushMessage msg;
      msg.message_id = m;
      msg.raw = store_->put_raw(R"({"messageId":)" + std::to_string(m) + "}");
      ASSERT_TRUE(store_->add_push_message(live_, msg));
    }
    store_->store_partial(live_, sample_result(3, 6.57, 46.53));
    raw_ = {"walk one", "broken walk", "waiting walk", "{}", R"({"messageId":2})"};
  }

  std::vector<std::string> all_session_ids() const {
    return query(gpkg(), "SELECT id FROM sessions ORDER BY fid");
  }

  std::string target_;
  std::vector<std::pair<std::string, Role>> tokens_;
  std::string done_, failed_, queued_, live_;
  std::vector<std::string> raw_;
};

TEST_F(MigrateTest, TheCopyAnswersTheSame) {
  std::vector<std::string> log;
  const auto copied =
      migrate_store(gpkg(), target_, [&](const std::string& l) { log.push_back(l); });
  EXPECT_EQ(copied.raw_uploads, 7);  // 3 uploads (the deleted one's file went), {}, 3 messages
  EXPECT_EQ(log.size(), 12u);        // raw uploads and 11 tables

  const auto check = check_migration(gpkg(), target_);
  for (const auto& d : check.differences) ADD_FAILURE() << d;
  EXPECT_TRUE(check.same());
  for (const auto& c : check.counts) EXPECT_EQ(c.source, c.target) << c.table;
  // The feature pages were read through both stores' readers, not left out.
  for (const auto& n : check.notes) ADD_FAILURE() << n;

  // Row for row, independently of the check: ids, fids, timestamps to the millisecond.
  for (const std::string table : {"steps", "trajectories", "gnss_fixes", "control_points"}) {
    const auto fids = query(gpkg(), "SELECT fid FROM " + table + " ORDER BY fid");
    EXPECT_FALSE(fids.empty()) << table;
    EXPECT_EQ(pg_query(target_, "SELECT fid::text AS f FROM " + table + " ORDER BY fid"), fids)
        << table;
    // The next feature's fid is past every fid the GeoPackage ever gave (the deleted ones too).
    const auto seq =
        query_one(gpkg(), "SELECT seq FROM sqlite_sequence WHERE name = '" + table + "'");
    EXPECT_EQ(pg_one(target_, "SELECT nextval(pg_get_serial_sequence('" + table + "', 'fid'))"),
              std::to_string(std::stoll(seq) + 1))
        << table;
  }
  EXPECT_EQ(pg_query(target_,
                     "SELECT traverse_iso(created_at) || ' ' || "
                     "traverse_iso(updated_at) FROM sessions ORDER BY fid"),
            query(gpkg(), "SELECT created_at || ' ' || updated_at FROM sessions ORDER BY fid"));
  EXPECT_EQ(pg_query(target_, "SELECT traverse_iso(time) FROM steps ORDER BY fid"),
            query(gpkg(), "SELECT time FROM steps ORDER BY fid"));
  // The PostGIS store's per-session extents, from the features.
  EXPECT_EQ(pg_one(target_,
                   "SELECT min_x || ' ' || max_y FROM session_extents "
                   "WHERE table_name = 'steps' AND session_id = '" +
                       done_ + "'"),
            pg_one(target_,
                   "SELECT ST_XMin(ST_Extent(geom)) || ' ' || ST_YMax(ST_Extent(geom)) "
                   "FROM steps WHERE session_id = '" +
                       done_ + "'"));
  EXPECT_EQ(pg_one(target_, "SELECT count(*) FROM session_extents"), "8");  // 2 sessions x 4

  // Through the PostgreSQL store, as the server reads it.
  const auto copy = open_store(target_);
  for (const auto& id : all_session_ids()) {
    const auto a = store_->session(id), b = copy->session(id);
    ASSERT_TRUE(a && b) << id;
    EXPECT_EQ(record_text(*b), record_text(*a));
    EXPECT_EQ(copy->trajectory_geojson(id), store_->trajectory_geojson(id)) << id;
    for (const std::string table : {"steps", "trajectories", "gnss_fixes", "control_points"})
      EXPECT_EQ(copy->count_features(table, id), store_->count_features(table, id)) << table;
  }
  EXPECT_EQ(copy->session(done_)->status, SessionStatus::done);
  EXPECT_EQ(copy->session(failed_)->error, "line 3: field 'accel' is missing");
  EXPECT_EQ(copy->session(queued_)->status, SessionStatus::queued);
  EXPECT_EQ(copy->session(live_)->status, SessionStatus::live);
  EXPECT_EQ(copy->push_messages(live_).size(), 3u);
  EXPECT_EQ(copy->live_session("dev-1", "sensorlogger-session-1", "")->id, live_);
  // Every token still authenticates, with its id and role; the revoked one does not.
  for (const auto& [token, role] : tokens_) {
    const auto a = store_->find_token(token), b = copy->find_token(token);
    ASSERT_TRUE(b) << token;
    EXPECT_EQ(b->id, a->id);
    EXPECT_EQ(b->role, role);
    EXPECT_EQ(b->created_at, a->created_at);
  }
  EXPECT_FALSE(copy->find_token("tok-revoked-012345678"));
  EXPECT_EQ(copy->tokens().size(), 4u);
  EXPECT_EQ(copy->subject("walker")->step_a_m, 0.31);
  EXPECT_EQ(copy->device("dev-1")->model, "Pixel 7");
  // The raw bytes, identical.
  for (const auto& bytes : raw_) EXPECT_EQ(copy->read_raw(sha256_hex(bytes)), bytes);
  // The queued session's job is still to do, on the copy.
  const auto job = copy->claim_job();
  ASSERT_TRUE(job);
  EXPECT_EQ(job->session_id, queued_);
}

TEST_F(MigrateTest, TheCheckFindsWhatDiffers) {
  migrate_store(gpkg(), target_);
  pg::Connection c(target_);
  c.exec("UPDATE tokens SET revoked = true WHERE name = 'reader-1'");
  c.exec("UPDATE steps SET geom = ST_SetSRID(ST_MakePoint(0, 0, 0), 4326) WHERE fid = 2");
  c.exec(
      "DELETE FROM raw_uploads WHERE sha256 NOT IN (SELECT raw_sha256 FROM sessions "
      "UNION SELECT raw_sha256 FROM push_messages)");  // none: every upload is referenced
  c.exec("UPDATE session_documents SET trajectory_geojson = trajectory_geojson || ' '");
  const auto check = check_migration(gpkg(), target_);
  EXPECT_FALSE(check.same());
  std::string all;
  for (const auto& d : check.differences) all += d + "\n";
  EXPECT_NE(all.find("tokens: row"), std::string::npos) << all;
  EXPECT_NE(all.find("revoked: f in the source, t in the target"), std::string::npos) << all;
  EXPECT_NE(all.find("steps: row 2, geom"), std::string::npos) << all;
  EXPECT_NE(all.find("session_documents: row"), std::string::npos) << all;
  EXPECT_NE(all.find("the trajectory documents differ"), std::string::npos) << all;
  EXPECT_NE(all.find("steps: the first page of 100 features differs"), std::string::npos) << all;
}

TEST_F(MigrateTest, RefusesATargetThatHoldsAStore) {
  migrate_store(gpkg(), target_);
  const auto sessions = pg_one(target_, "SELECT count(*) FROM sessions");
  try {
    migrate_store(gpkg(), target_);
    FAIL() << "a second copy into the same database was not refused";
  } catch (const MigrationRefused& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("already holds a Traverse store"), std::string::npos) << what;
    EXPECT_NE(what.find("sessions, tokens"), std::string::npos) << what;
    EXPECT_NE(what.find("empty database"), std::string::npos) << what;
  }
  EXPECT_EQ(pg_one(target_, "SELECT count(*) FROM sessions"), sessions);
}

TEST_F(MigrateTest, RefusesWhatIsNotATraverseGeoPackage) {
  auto refusal = [&](const std::string& from) {
    try {
      migrate_store(from, target_);
    } catch (const MigrationRefused& e) {
      return std::string(e.what());
    }
    return std::string("<not refused>");
  };
  const auto text = dir_ / "notes.gpkg";
  std::ofstream(text) << "these are my notes, not a database\n";
  EXPECT_NE(refusal(text.string()).find("not an SQLite database"), std::string::npos);
  EXPECT_NE(refusal((dir_ / "nothing.gpkg").string()).find("no such file"), std::string::npos);
  // An SQLite database that is not a GeoPackage.
  const auto other = (dir_ / "other.sqlite").string();
  {
    sqlite::Connection c(other, sqlite::Connection::Role::writer, 1000);
    c.exec("CREATE TABLE t (x)");
  }
  EXPECT_NE(refusal(other).find("not a GeoPackage"), std::string::npos);
  // A Traverse GeoPackage at another schema version.
  {
    sqlite::Connection c(gpkg(), sqlite::Connection::Role::writer, 1000);
    c.exec("UPDATE traverse_schema SET version = 99");
  }
  EXPECT_NE(refusal(dir_.string()).find("schema version 99, newer"), std::string::npos);
  // Refused before anything was written, the schema too.
  EXPECT_EQ(pg_one(target_, "SELECT to_regclass('sessions') IS NULL"), "t");
}

TEST_F(MigrateTest, AFailedCopyLeavesTheTargetEmpty) {
  // A raw upload damaged on disk: found half way, after the first rows were sent.
  const auto sha = sha256_hex("waiting walk");
  std::ofstream(dir_ / "raw" / sha.substr(0, 2) / sha, std::ios::trunc) << "waiting walk, changed";
  try {
    migrate_store(gpkg(), target_);
    FAIL() << "a damaged raw upload was copied";
  } catch (const MigrationRefused&) {
    FAIL() << "a damaged upload is a failure, not a refusal";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("does not hash to its name"), std::string::npos);
  }
  for (const std::string table : {"raw_uploads", "sessions", "tokens", "steps"})
    EXPECT_EQ(pg_one(target_, "SELECT count(*) FROM " + table), "0") << table;
}

TEST_F(MigrateTest, RefusesAStoreMissingARawUpload) {
  const auto sha = sha256_hex("walk one");
  std::filesystem::remove(dir_ / "raw" / sha.substr(0, 2) / sha);
  try {
    migrate_store(gpkg(), target_);
    FAIL() << "a store missing a raw upload was copied";
  } catch (const MigrationRefused& e) {
    EXPECT_NE(std::string(e.what()).find("session " + done_ + " refers to " + sha),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace traverse::db::testing
