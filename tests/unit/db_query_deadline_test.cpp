// Every feature query has a deadline: SQLite stops a statement still running at it (the progress
// handler), the reader throws QueryTimeout naming the limit, and the connection serves the next
// query as before.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

#include "db/sqlite_connection.hpp"
#include "db_fixture.hpp"

namespace traverse::db {
namespace {

using testing::StoreTest;

TEST(ConnectionDeadline, StopsAStatementThatWouldNeverEnd) {
  const auto path = std::filesystem::temp_directory_path() / ("traverse-deadline-" + random_hex(8));
  {
    sqlite::Connection c(path.string(), sqlite::Connection::Role::writer, 1000);
    sqlite::Statement endless(
        c,
        "WITH RECURSIVE n(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM n) SELECT count(*) FROM n");
    c.set_deadline(std::chrono::steady_clock::now() + std::chrono::milliseconds(20));
    try {
      endless.step();
      ADD_FAILURE() << "the endless count returned";
    } catch (const StoreError& e) {
      EXPECT_NE(std::string(e.what()).find("interrupt"), std::string::npos) << e.what();
    }
    c.set_deadline(std::nullopt);
    sqlite::Statement one(c, "SELECT 1");
    ASSERT_TRUE(one.step());
    EXPECT_EQ(one.integer(0), 1);
  }
  std::filesystem::remove(path);
}

class QueryDeadlineTest : public StoreTest {
 protected:
  void SetUp() override {
    StoreTest::SetUp();
    upload("deadline walk");
    const auto job = store_->claim_job();
    ASSERT_TRUE(job);
    store_->finish_job(*job, testing::sample_result(3000));
  }

  // Steps inside a ring of 20,000 positions: every candidate row is tested against each edge.
  static FeatureQuery costly() {
    FeatureQuery q;
    q.filter.kind = Filter::Kind::intersects;
    q.filter.column = "geom";
    std::vector<std::array<double, 2>> ring;
    for (int i = 0; i <= 20000; ++i) {
      const double a = 2 * std::numbers::pi * i / 20000;
      ring.push_back({6.56 + 0.5 * std::cos(a), 46.52 + 0.5 * std::sin(a)});
    }
    q.filter.shape.parts = {ring};
    return q;
  }
};

TEST_P(QueryDeadlineTest, EveryReadStopsAtItsDeadline) {
  const FeatureReader& reader = store_->features();
  FeatureQuery q = costly();
  ASSERT_EQ(reader.count_features(q), 3000);  // the default deadline leaves it time
  q.session_id = "another";                   // not the cached count
  q.deadline = QueryDeadline::in(0.001);
  try {
    reader.count_features(q);
    ADD_FAILURE() << "the count outlived its deadline";
  } catch (const QueryTimeout& e) {
    EXPECT_NE(std::string(e.what()).find("longer than 0.001 s"), std::string::npos) << e.what();
  }
  q.session_id.clear();
  q.deadline = QueryDeadline::in(0.001);
  EXPECT_THROW(reader.read_features(q, [](const FeatureRow&) { return true; }), QueryTimeout);
  q.deadline = QueryDeadline::in(0.001);
  EXPECT_THROW(reader.open_features(q), QueryTimeout);
  // A ReaderBusy: the services that answer it 503 answer this too.
  q.deadline = QueryDeadline::in(-1);
  EXPECT_THROW(reader.read_features(q, [](const FeatureRow&) { return true; }), ReaderBusy);
  // The connections serve on.
  FeatureQuery all;
  int rows = 0;
  reader.read_features(all, [&](const FeatureRow&) { return ++rows > 0; });
  EXPECT_EQ(rows, 3000);
}

TEST_P(QueryDeadlineTest, ACursorIsChargedOnlyForItsTimeInTheDatabase) {
  const FeatureReader& reader = store_->features();
  FeatureQuery q;
  q.deadline = QueryDeadline::in(0.5);
  auto cursor = reader.open_features(q);
  int rows = 0;
  while (cursor->next()) {
    if (++rows == 10) std::this_thread::sleep_for(std::chrono::milliseconds(600));  // a slow client
  }
  EXPECT_EQ(rows, 3000);
}

TRAVERSE_ON_EVERY_STORE(QueryDeadlineTest);

}  // namespace
}  // namespace traverse::db
