#include <gtest/gtest.h>

#include "db/migrations.hpp"
#include "db_fixture.hpp"

namespace traverse::db::testing {
namespace {

using MigrationsTest = SqliteStoreTest;

TEST_F(MigrationsTest, ReopeningAppliesNothingTwiceAndKeepsData) {
  const auto known = std::to_string(schema_migrations().size());
  EXPECT_EQ(query_one(gpkg(), "SELECT version FROM traverse_schema"), known);
  const auto id = upload("kept").session.id;
  reopen();
  reopen();
  EXPECT_EQ(query(gpkg(), "SELECT version FROM traverse_schema"), std::vector<std::string>{known});
  EXPECT_EQ(query_one(gpkg(), "SELECT count(*) FROM gpkg_spatial_ref_sys"), "3");
  EXPECT_EQ(query_one(gpkg(), "SELECT count(*) FROM gpkg_extensions"), "4");
  ASSERT_TRUE(store_->session(id));
  EXPECT_EQ(store_->job_counts().queued, 1);
}

// Migration 4: a step says which datum its altitude is in. A file from before it keeps its
// steps, which say nothing (NULL: they were either); the steps written after it say.
TEST_F(MigrationsTest, StepsGainTheirAltitudeDatum) {
  const auto old_id = upload("before").session.id;
  auto job = store_->claim_job();
  ASSERT_TRUE(job);
  store_->finish_job(*job, sample_result(3));
  store_.reset();
  {  // back to version 3: the column as it was not
    sqlite::Connection c(gpkg(), sqlite::Connection::Role::writer, 1000);
    c.exec("ALTER TABLE steps DROP COLUMN altitude_datum; UPDATE traverse_schema SET version = 3");
  }
  EXPECT_EQ(query_one(gpkg(),
                      "SELECT count(*) FROM pragma_table_info('steps') WHERE name = "
                      "'altitude_datum'"),
            "0");
  reopen();
  EXPECT_EQ(query_one(gpkg(), "SELECT version FROM traverse_schema"), "4");
  EXPECT_EQ(
      query(gpkg(), "SELECT coalesce(altitude_datum, 'NULL') FROM steps WHERE session_id = '" +
                        old_id + "'"),
      (std::vector<std::string>{"NULL", "NULL", "NULL"}));
  upload("after");
  job = store_->claim_job();
  ASSERT_TRUE(job);
  SessionResult r = sample_result(2);
  r.steps[1].altitude_datum = "ellipsoid";
  store_->finish_job(*job, r);
  EXPECT_EQ(query(gpkg(), "SELECT altitude_datum FROM steps WHERE session_id <> '" + old_id +
                              "' ORDER BY \"index\""),
            (std::vector<std::string>{"start", "ellipsoid"}));
}

TEST_F(MigrationsTest, NewerDatabaseIsRefused) {
  store_.reset();
  {
    sqlite::Connection c(gpkg(), sqlite::Connection::Role::writer, 1000);
    c.exec("UPDATE traverse_schema SET version = 999");
  }
  try {
    store_ = open_sqlite_store(dir_.string());
    FAIL() << "opened a database from the future";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("newer than this program"), std::string::npos) << e.what();
  }
}

TEST_F(MigrationsTest, NotADatabaseIsAClearError) {
  store_.reset();
  const auto other = dir_ / "other";
  std::filesystem::create_directories(other);
  std::ofstream(other / "traverse.gpkg") << "this is not an SQLite file at all, just some text....";
  EXPECT_THROW(open_sqlite_store(other.string()), StoreError);
}

}  // namespace
}  // namespace traverse::db::testing
