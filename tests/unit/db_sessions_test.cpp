#include <gtest/gtest.h>

#include <set>

#include "db_fixture.hpp"

namespace traverse::db::testing {
namespace {

using SessionsTest = StoreTest;

TEST_P(SessionsTest, CreateQueuesAJobInTheSameTransaction) {
  const auto r = upload("bytes", "client-1");
  EXPECT_EQ(r.outcome, CreateOutcome::created);
  EXPECT_EQ(r.session.id.size(), 32u);
  EXPECT_EQ(r.session.id.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(r.session.status, SessionStatus::queued);
  EXPECT_EQ(r.session.created_at.size(), 24u);
  EXPECT_EQ(store_->job_counts().queued, 1);
  const auto back = store_->session(r.session.id);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->client_id, "client-1");
  EXPECT_EQ(back->raw.sha256, sha256_hex("bytes"));
  EXPECT_EQ(back->raw.bytes, 5);
  EXPECT_EQ(back->created_at, r.session.created_at);
  EXPECT_FALSE(store_->session("no-such-session"));
}

TEST_P(SessionsTest, RawMustBeStoredFirst) {
  NewSession s;
  s.format = "native";
  s.raw = {sha256_hex("never put"), 9};
  EXPECT_THROW(store_->create_session(s), StoreError);
  EXPECT_EQ(store_->job_counts().queued, 0);
}

TEST_P(SessionsTest, IdempotencyAndConflict) {
  const auto first = upload("walk A", "c1");
  // Same client id, same bytes: the same session, no second job.
  const auto again = upload("walk A", "c1");
  EXPECT_EQ(again.outcome, CreateOutcome::existing);
  EXPECT_EQ(again.session.id, first.session.id);
  // Same bytes without an id, or under another id: the same session.
  EXPECT_EQ(upload("walk A").session.id, first.session.id);
  EXPECT_EQ(upload("walk A").outcome, CreateOutcome::existing);
  EXPECT_EQ(upload("walk A", "c2").session.id, first.session.id);
  // Same client id, other bytes: conflict, nothing changes.
  const auto clash = upload("walk B", "c1");
  EXPECT_EQ(clash.outcome, CreateOutcome::conflict);
  EXPECT_EQ(clash.session.id, first.session.id);
  EXPECT_EQ(store_->job_counts().queued, 1);
  EXPECT_EQ(store_->sessions({}).sessions.size(), 1u);
  // The client id is the device's own: another device may use it.
  EXPECT_EQ(upload("walk C", "c1", "dev-2").outcome, CreateOutcome::created);
}

TEST_P(SessionsTest, PagingCoversEverySessionOnceNewestFirst) {
  std::set<std::string> created;
  for (int i = 0; i < 23; ++i) created.insert(upload("walk " + std::to_string(i)).session.id);
  std::vector<SessionRecord> seen;
  SessionQuery q;
  q.limit = 5;
  int pages = 0;
  do {
    const auto page = store_->sessions(q);
    ++pages;
    EXPECT_LE(page.sessions.size(), 5u);
    if (!page.next.empty()) {
      EXPECT_EQ(page.sessions.size(), 5u);
    }
    seen.insert(seen.end(), page.sessions.begin(), page.sessions.end());
    q.after = page.next;
  } while (!q.after.empty() && pages < 20);
  EXPECT_EQ(pages, 5);
  std::set<std::string> ids;
  for (const auto& s : seen) ids.insert(s.id);
  EXPECT_EQ(seen.size(), 23u);
  EXPECT_EQ(ids, created);
  for (std::size_t i = 1; i < seen.size(); ++i) {
    const auto& a = seen[i - 1];
    const auto& b = seen[i];
    EXPECT_TRUE(a.created_at > b.created_at || (a.created_at == b.created_at && a.id > b.id));
  }
  // A bare id works as a cursor too; a bad one is an error.
  q.after = seen[4].id;
  EXPECT_EQ(store_->sessions(q).sessions.front().id, seen[5].id);
  q.after = "nonsense";
  EXPECT_THROW(store_->sessions(q), StoreError);
}

TEST_P(SessionsTest, LimitIsClamped) {
  for (int i = 0; i < 3; ++i) upload("w" + std::to_string(i));
  SessionQuery q;
  q.limit = 0;
  EXPECT_EQ(store_->sessions(q).sessions.size(), 1u);
  q.limit = 100000;
  EXPECT_EQ(store_->sessions(q).sessions.size(), 3u);
}

TEST_P(SessionsTest, Filters) {
  const auto a = upload("a", "", "dev-a").session.id;
  const auto b = upload("b", "", "dev-b").session.id;
  upload("c", "", "dev-b");
  // a: done near Lausanne in 2023; b: done near Zurich; c stays queued.
  for (auto [id, lon, lat] : {std::tuple{a, 6.6, 46.5}, std::tuple{b, 8.5, 47.4}}) {
    const auto job = store_->claim_job();
    ASSERT_TRUE(job);
    auto r = sample_result(3, lon, lat);
    store_->finish_job(*job, r);
  }
  SessionQuery q;
  q.device_id = "dev-b";
  EXPECT_EQ(store_->sessions(q).sessions.size(), 2u);
  q = {};
  q.status = SessionStatus::done;
  EXPECT_EQ(store_->sessions(q).sessions.size(), 2u);
  q.status = SessionStatus::queued;
  EXPECT_EQ(store_->sessions(q).sessions.size(), 1u);
  q = {};
  q.bbox = std::array<double, 4>{6, 46, 7, 47};
  auto page = store_->sessions(q);
  ASSERT_EQ(page.sessions.size(), 1u);
  EXPECT_EQ(page.sessions[0].id, a);
  ASSERT_TRUE(page.sessions[0].bbox);
  EXPECT_NEAR((*page.sessions[0].bbox)[0], 6.6, 1e-9);
  q = {};
  q.from_unix = 1.7e9 + 1;  // overlaps the 1.5 s walks
  q.to_unix = 1.7e9 + 2;
  EXPECT_EQ(store_->sessions(q).sessions.size(), 2u);
  q.from_unix = 1.7e9 + 10;
  q.to_unix = 1.7e9 + 20;
  EXPECT_EQ(store_->sessions(q).sessions.size(), 0u);
  q = {};
  q.subject_id = "nobody";
  EXPECT_EQ(store_->sessions(q).sessions.size(), 0u);
}

TEST_P(SessionsTest, DeleteRemovesRawOnlyWhenUnreferenced) {
  const auto a = upload("shared bytes", "x").session;
  // A second session holding the same raw file (a push session whose first message it is).
  NewSession live;
  live.format = "sensorlogger-push";
  live.device_id = "dev-1";
  live.client_id = "sl-session";
  live.status = SessionStatus::live;
  live.raw = store_->put_raw("shared bytes");
  const auto b = store_->create_session(live).session;
  ASSERT_NE(a.id, b.id);
  const auto own = store_->put_raw("b's message");
  EXPECT_TRUE(store_->add_push_message(b.id, {1, own}));

  EXPECT_TRUE(store_->delete_session(a.id));
  EXPECT_FALSE(store_->session(a.id));
  EXPECT_EQ(store_->read_raw(a.raw.sha256), "shared bytes");  // b still refers to it
  EXPECT_FALSE(store_->delete_session(a.id));

  EXPECT_TRUE(store_->delete_session(b.id));
  EXPECT_THROW(store_->read_raw(a.raw.sha256), StoreError);
  EXPECT_THROW(store_->read_raw(own.sha256), StoreError);
  EXPECT_TRUE(store_->push_messages(b.id).empty());
}

TEST_P(SessionsTest, DeleteRemovesFeaturesAndJobs) {
  const auto id = upload("walk").session.id;
  const auto job = store_->claim_job();
  ASSERT_TRUE(job);
  store_->finish_job(*job, sample_result(7));
  EXPECT_EQ(store_->count_features("steps", id), 7);
  EXPECT_FALSE(store_->trajectory_geojson(id).empty());
  EXPECT_TRUE(store_->delete_session(id));
  for (const char* t : {"steps", "trajectories", "gnss_fixes", "control_points"})
    EXPECT_EQ(store_->count_features(t, ""), 0) << t;
  EXPECT_EQ(store_->job_counts().done, 0);
  EXPECT_TRUE(store_->trajectory_geojson(id).empty());
}

TEST_P(SessionsTest, CountFeaturesRejectsOtherTables) {
  EXPECT_THROW(store_->count_features("sessions", ""), StoreError);
  EXPECT_THROW(store_->count_features("steps; DROP TABLE steps", ""), StoreError);
  EXPECT_EQ(store_->count_features("steps", ""), 0);
}

TRAVERSE_ON_EVERY_STORE(SessionsTest);

}  // namespace
}  // namespace traverse::db::testing
