// Sessions belong to the device token that made them (schema 3): a device token's uploads and
// pushes are compared with its own sessions only, an admin's (empty token id) with all of them.
#include <gtest/gtest.h>

#include "db/migrations.hpp"
#include "db_fixture.hpp"

namespace traverse::db::testing {
namespace {

class TokenScopeTest : public StoreTest {
 protected:
  CreateResult upload_as(const std::string& token_id, const std::string& bytes,
                         const std::string& client_id = "", const std::string& device = "dev-a") {
    NewSession s;
    s.client_id = client_id;
    s.format = "native";
    s.device_id = device;
    s.raw = store_->put_raw(bytes);
    s.token_id = token_id;
    return store_->create_session(s);
  }
  CreateResult push_as(const std::string& token_id, const std::string& sl_session) {
    NewSession s;
    s.client_id = sl_session;
    s.format = "sensorlogger-push";
    s.device_id = "phone-a";
    s.status = SessionStatus::live;
    s.raw = store_->put_raw("{\"messageId\":0," + token_id + "}");
    s.token_id = token_id;
    return store_->create_session(s);
  }
};

TEST_P(TokenScopeTest, AnotherTokensBytesOrClientIdMakeItsOwnSession) {
  const auto a = upload_as("tok-a", "walk A", "c1");
  ASSERT_EQ(a.outcome, CreateOutcome::created);
  EXPECT_EQ(a.session.token_id, "tok-a");
  EXPECT_EQ(store_->session(a.session.id)->token_id, "tok-a");
  // B sends A's bytes, then reuses A's client id with other bytes: nothing of A's comes back.
  const auto b = upload_as("tok-b", "walk A", "c1");
  EXPECT_EQ(b.outcome, CreateOutcome::created);
  EXPECT_NE(b.session.id, a.session.id);
  const auto b2 = upload_as("tok-b", "walk A");
  EXPECT_EQ(b2.session.id, b.session.id);  // B's own retry is idempotent
  const auto clash = upload_as("tok-c", "walk C", "c1");
  EXPECT_EQ(clash.outcome, CreateOutcome::created);
  // A's own conflict still names A's session.
  const auto own = upload_as("tok-a", "walk D", "c1");
  EXPECT_EQ(own.outcome, CreateOutcome::conflict);
  EXPECT_EQ(own.session.id, a.session.id);
  // An admin (no token id) is matched against every session, as before.
  EXPECT_EQ(upload_as("", "walk A").session.id, a.session.id);
  EXPECT_EQ(upload_as("", "walk A", "c1").outcome, CreateOutcome::existing);
  EXPECT_EQ(store_->sessions({}).sessions.size(), 3u);
}

TEST_P(TokenScopeTest, PushSessionsAreFoundInTheirTokensScope) {
  const auto a = push_as("tok-a", "sl-1");
  ASSERT_EQ(a.outcome, CreateOutcome::created);
  EXPECT_EQ(store_->live_session("phone-a", "sl-1", "tok-a")->id, a.session.id);
  EXPECT_FALSE(store_->live_session("phone-a", "sl-1", "tok-b"));
  const auto b = push_as("tok-b", "sl-1");  // B naming A's device and sessionId
  EXPECT_EQ(b.outcome, CreateOutcome::created);
  EXPECT_NE(b.session.id, a.session.id);
  EXPECT_EQ(store_->live_session("phone-a", "sl-1", "tok-b")->id, b.session.id);
  EXPECT_EQ(store_->live_session("phone-a", "sl-1", "tok-a")->id, a.session.id);
  // Unscoped (an admin), the oldest live one.
  EXPECT_EQ(store_->live_session("phone-a", "sl-1", "")->id, a.session.id);
  ASSERT_TRUE(store_->close_push(a.session.id));
  EXPECT_EQ(store_->live_session("phone-a", "sl-1", "")->id, b.session.id);
}

TEST_P(TokenScopeTest, MigrationThreeKeepsOlderSessionsUnscoped) {
  if (postgres()) GTEST_SKIP() << "a GeoPackage schema migration (PostgreSQL starts at its own 1)";
  // A store at schema 2 holding one session, as an older release left it.
  store_.reset();
  std::filesystem::remove_all(dir_);
  std::filesystem::create_directories(dir_);
  {
    sqlite::Connection c(gpkg(), sqlite::Connection::Role::writer, 1000);
    c.exec(schema_migrations()[0]);
    c.exec(schema_migrations()[1]);
    c.exec(
        "CREATE TABLE traverse_schema (version INTEGER NOT NULL);"
        "INSERT INTO traverse_schema (version) VALUES (2);"
        "INSERT INTO sessions (id, client_id, format, device_id, raw_sha256, raw_bytes, status, "
        "created_at, updated_at) VALUES ('old', 'c1', 'native', 'dev-a', '" +
        sha256_hex("walk before") +
        "', 11, 'done', '2026-01-01T00:00:00.000Z', "
        "'2026-01-01T00:00:00.000Z');");
  }
  reopen();
  EXPECT_EQ(query_one(gpkg(), "SELECT version FROM traverse_schema"),
            std::to_string(schema_migrations().size()));
  EXPECT_EQ(store_->session("old")->token_id, "");
  // Its client id now unique per token: a device token reusing it makes its own session.
  EXPECT_EQ(upload_as("tok-a", "walk after", "c1").outcome, CreateOutcome::created);
  EXPECT_EQ(upload_as("", "walk before", "c1").session.id, "old");
}

TRAVERSE_ON_EVERY_STORE(TokenScopeTest);

}  // namespace
}  // namespace traverse::db::testing
