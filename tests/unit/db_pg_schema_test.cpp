// The PostgreSQL store's schema: created on an empty database, migrated once by instances
// starting together, refused when newer, and what a database without PostGIS is told.
#include <gtest/gtest.h>

#include <thread>

#include "db/postgres/schema.hpp"
#include "db/postgres/store.hpp"
#include "db_fixture.hpp"

namespace traverse::db::testing {
namespace {

class PgSchemaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    const auto uri = traverse::testing::fresh_pg_database(&why);
    if (!uri) GTEST_SKIP() << "PostgreSQL store not tested: " << why;
    uri_ = *uri;
  }
  std::string one(const std::string& sql) {
    pg::Connection c(uri_);
    const auto r = c.exec(sql);
    return r.rows() && !r.is_null(0, 0) ? r.text(0, 0) : "NULL";
  }
  std::string uri_;
};

TEST_F(PgSchemaTest, AnEmptyDatabaseGetsEveryTableAndTheLayers) {
  open_store(uri_);
  EXPECT_EQ(one("SELECT max(version) FROM traverse_schema"),
            std::to_string(pg::schema_migrations().size()));
  // The layers as PostGIS registers them: what QGIS and ogrinfo list.
  EXPECT_EQ(one("SELECT string_agg(f_table_name || ' ' || type || ' ' || coord_dimension || ' ' "
                "|| srid, ', ' ORDER BY f_table_name) FROM geometry_columns"),
            "control_points POINT 2 4326, gnss_fixes POINT 2 4326, steps POINT 3 4326, "
            "trajectories LINESTRING 3 4326");
  for (const char* t : {"steps", "trajectories", "gnss_fixes", "control_points"})
    EXPECT_EQ(one(std::string("SELECT count(*) FROM pg_indexes WHERE tablename = '") + t +
                  "' AND indexdef LIKE '%USING gist (geom, fid)%'"),
              "1")
        << t;
  for (const char* t : {"sessions", "devices", "subjects", "tokens", "jobs", "push_messages",
                        "raw_uploads", "session_documents", "session_extents"})
    EXPECT_EQ(one(std::string("SELECT to_regclass('") + t + "') IS NOT NULL"), "t") << t;
}

TEST_F(PgSchemaTest, InstancesStartingTogetherMigrateOnce) {
  std::vector<std::thread> starting;
  std::atomic<int> failed{0};
  for (int i = 0; i < 4; ++i)
    starting.emplace_back([&] {
      try {
        open_store(uri_);
      } catch (const std::exception&) {
        ++failed;
      }
    });
  for (auto& t : starting) t.join();
  EXPECT_EQ(failed, 0);
  EXPECT_EQ(one("SELECT count(*) FROM traverse_schema"), "1");
  EXPECT_EQ(one("SELECT count(*) FROM traverse_generation"), "1");
}

TEST_F(PgSchemaTest, ReopeningKeepsDataAndANewerSchemaIsRefused) {
  {
    auto store = open_store(uri_);
    store->create_token("tvs_kept_across_reopening_0001", "kept", Role::admin);
  }
  auto again = open_store(uri_);
  EXPECT_TRUE(again->find_token("tvs_kept_across_reopening_0001"));
  again.reset();
  one("UPDATE traverse_schema SET version = 999 RETURNING 1");
  try {
    open_store(uri_);
    FAIL() << "opened a database from the future";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("newer than this program knows"), std::string::npos)
        << e.what();
  }
}

TEST_F(PgSchemaTest, WithoutPostGisTheMessageSaysWhatToDo) {
  // A role that may create tables but not the PostGIS extension (it is not a trusted one), in a
  // database made from template0, which has no PostGIS.
  const std::string name = "nopostgis_" + random_hex(8);
  {
    pg::Connection c(uri_);
    c.exec("CREATE ROLE " + name + " LOGIN");
    c.exec("CREATE DATABASE " + name + " OWNER " + name + " TEMPLATE template0");
  }
  const std::string base = uri_.substr(0, uri_.rfind('/'));
  const std::string at = base.substr(0, base.find("postgres@")) + name + "@" +
                         base.substr(base.find('@') + 1) + "/" + name;
  try {
    open_store(at);
    FAIL() << "opened a store without PostGIS";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("needs the PostGIS extension"), std::string::npos) << what;
    EXPECT_NE(what.find("CREATE EXTENSION postgis"), std::string::npos) << what;
  }
}

TEST_F(PgSchemaTest, AnUnreachableDatabaseIsAClearErrorWithoutItsPassword) {
  try {
    open_store("postgresql://walker:s3cret-pass@127.0.0.1:1/traverse?connect_timeout=2");
    FAIL() << "connected to nothing";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cannot connect to the PostgreSQL store"), std::string::npos) << what;
    EXPECT_EQ(what.find("s3cret-pass"), std::string::npos) << what;
    EXPECT_NE(what.find("walker:***@127.0.0.1:1"), std::string::npos) << what;
  }
}

TEST(PgRedacted, PasswordsAreHiddenInEveryForm) {
  EXPECT_EQ(pg::redacted("postgresql://u:pw@h:5432/db"), "postgresql://u:***@h:5432/db");
  EXPECT_EQ(pg::redacted("postgres://u@h/db"), "postgres://u@h/db");
  EXPECT_EQ(pg::redacted("postgresql://h/db?user=u&password=pw&sslmode=require"),
            "postgresql://h/db?user=u&password=***&sslmode=require");
  EXPECT_EQ(pg::redacted("host=h password='a b\\'c' dbname=d"), "host=h password=*** dbname=d");
  EXPECT_TRUE(pg::is_postgres_uri("postgresql://h/db"));
  EXPECT_FALSE(pg::is_postgres_uri("./traverse-data"));
}

}  // namespace
}  // namespace traverse::db::testing
