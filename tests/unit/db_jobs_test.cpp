#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "db/postgres/store.hpp"
#include "db_fixture.hpp"

namespace traverse::db::testing {
namespace {

using JobsTest = StoreTest;

TEST_P(JobsTest, LifecycleOldestFirst) {
  const auto a = upload("first").session.id;
  const auto b = upload("second").session.id;
  auto job = store_->claim_job();
  ASSERT_TRUE(job);
  EXPECT_EQ(job->session_id, a);
  EXPECT_EQ(to_string(job->kind), "reconstruct");
  EXPECT_EQ(job->attempts, 1);
  EXPECT_EQ(store_->session(a)->status, SessionStatus::processing);
  EXPECT_EQ(store_->job_counts().processing, 1);
  EXPECT_EQ(store_->job_counts().queued, 1);

  store_->finish_job(*job, sample_result(5));
  const auto done = store_->session(a);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->status, SessionStatus::done);
  EXPECT_EQ(done->steps, 5);
  EXPECT_DOUBLE_EQ(done->distance_m, 3.5);
  EXPECT_DOUBLE_EQ(*done->start_unix, 1.7e9);
  EXPECT_EQ(done->summary_json, R"({"steps":5})");
  EXPECT_EQ(store_->trajectory_geojson(a), R"({"type":"FeatureCollection","features":[]})");
  EXPECT_EQ(store_->count_features("steps", a), 5);
  EXPECT_EQ(store_->count_features("trajectories", a), 1);
  EXPECT_EQ(store_->count_features("gnss_fixes", a), 1);
  EXPECT_EQ(store_->count_features("control_points", a), 1);

  auto second = store_->claim_job();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->session_id, b);
  store_->fail_job(*second, "line 3: field 'accel' is missing");
  const auto failed = store_->session(b);
  EXPECT_EQ(failed->status, SessionStatus::failed);
  EXPECT_EQ(failed->error, "line 3: field 'accel' is missing");
  EXPECT_FALSE(store_->claim_job());
  const auto n = store_->job_counts();
  EXPECT_EQ(n.done, 1);
  EXPECT_EQ(n.failed, 1);
  EXPECT_EQ(n.queued + n.processing, 0);
  // A job cannot be ended twice.
  EXPECT_THROW(store_->finish_job(*job, sample_result(1)), StoreError);
}

TEST_P(JobsTest, WhatAWalkTaughtIsStoredWithItsResult) {
  const auto id = upload("walk").session.id;
  auto job = store_->claim_job();
  ASSERT_TRUE(job);
  SessionResult r = sample_result(5);
  SubjectRecord learnt;
  learnt.id = "walker-7";
  learnt.step_a_m = 0.31;
  learnt.step_b_m_per_hz = 0.22;
  learnt.sessions_learnt = 1;
  r.learnt_subject = learnt;
  const std::uint64_t before = store_->features().generation();
  store_->finish_job(*job, r);
  // One commit: the session done and the subject.
  EXPECT_EQ(store_->features().generation(), before + 1);
  EXPECT_EQ(store_->session(id)->status, SessionStatus::done);
  const auto s = store_->subject("walker-7");
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(*s->step_a_m, 0.31);
  EXPECT_EQ(s->sessions_learnt, 1);
}

TEST_P(JobsTest, RecoverAfterSimulatedCrash) {
  // PostgreSQL: instances share the queue, so a job is another's until its lease runs out.
  if (postgres()) store_ = open_postgres_store(spec_, {.connections = 4, .job_lease_s = 0.5});
  const auto id = upload("walk").session.id;
  auto job = store_->claim_job();
  ASSERT_TRUE(job);
  reopen();  // the worker died: closed without finishing
  EXPECT_EQ(store_->session(id)->status, SessionStatus::processing);
  if (postgres()) {
    EXPECT_EQ(store_->recover_jobs(), 0);  // still leased: maybe another instance's, running
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
  }
  EXPECT_EQ(store_->recover_jobs(), 1);
  EXPECT_EQ(store_->session(id)->status, SessionStatus::queued);
  EXPECT_EQ(store_->recover_jobs(), 0);
  auto again = store_->claim_job();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->id, job->id);
  EXPECT_EQ(again->attempts, 2);
  store_->finish_job(*again, sample_result(2));
  EXPECT_EQ(store_->session(id)->status, SessionStatus::done);
}

TEST_P(JobsTest, ALeaseRenewedHoldsAndOneRunOutIsClaimedAgainOnce) {
  if (!postgres()) GTEST_SKIP() << "leases are the shared queue's (one GeoPackage, one process)";
  const PgStoreOptions short_lease{.connections = 4, .job_lease_s = 0.6};
  auto a = open_postgres_store(spec_, short_lease);  // two instances on one database
  auto b = open_postgres_store(spec_, short_lease);
  const auto id = upload("walk").session.id;
  auto first = a->claim_job();
  ASSERT_TRUE(first);
  // A renews its lease (every 0.2 s) while its job runs: B finds nothing to take.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_FALSE(b->claim_job());
  a.reset();  // A dies (kill -9: it renews no more)
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  auto second = b->claim_job();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->id, first->id);
  EXPECT_EQ(second->attempts, 2);
  // Had A come back with its result, it would be refused: the job finishes once.
  auto a_again = open_postgres_store(spec_, short_lease);
  EXPECT_THROW(a_again->finish_job(*first, sample_result(3)), StoreError);
  b->finish_job(*second, sample_result(2));
  EXPECT_EQ(store_->session(id)->status, SessionStatus::done);
  EXPECT_EQ(store_->count_features("steps", id), 2);
  EXPECT_EQ(store_->job_counts().done, 1);
}

TEST_P(JobsTest, FinishReplacesAnEarlierResult) {
  const auto id = upload("walk").session.id;
  store_->finish_job(*store_->claim_job(), sample_result(9));
  const auto other = upload("other walk").session.id;
  store_->finish_job(*store_->claim_job(), sample_result(3));

  EXPECT_TRUE(store_->reprocess(id, R"({"mode":"realtime"})"));
  EXPECT_FALSE(store_->reprocess("missing", "{}"));
  const auto queued = store_->session(id);
  EXPECT_EQ(queued->status, SessionStatus::queued);
  EXPECT_EQ(queued->params_json, R"({"mode":"realtime"})");
  EXPECT_EQ(store_->count_features("steps", id), 9);  // the old result stays until replaced
  auto job = store_->claim_job();
  ASSERT_TRUE(job);
  EXPECT_EQ(job->session_id, id);
  auto r = sample_result(4);
  r.trajectory.mode = "realtime";
  store_->finish_job(*job, r);
  EXPECT_EQ(store_->count_features("steps", id), 4);
  EXPECT_EQ(store_->count_features("trajectories", id), 1);
  EXPECT_EQ(store_->count_features("steps", other), 3);  // other sessions untouched
  EXPECT_EQ(store_->session(id)->steps, 4);
  EXPECT_EQ(store_->read_raw(store_->session(id)->raw.sha256), "walk");
}

TEST_P(JobsTest, ReprocessWhileProcessingKeepsTheSessionQueued) {
  const auto id = upload("walk").session.id;
  auto running = store_->claim_job();
  ASSERT_TRUE(running);
  EXPECT_TRUE(store_->reprocess(id, "{}"));
  EXPECT_TRUE(store_->reprocess(id, R"({"x":1})"));  // one queued job is enough
  EXPECT_EQ(store_->job_counts().queued, 1);
  store_->finish_job(*running, sample_result(2));
  EXPECT_EQ(store_->session(id)->status, SessionStatus::queued);
  store_->finish_job(*store_->claim_job(), sample_result(3));
  EXPECT_EQ(store_->session(id)->status, SessionStatus::done);
}

TEST_P(JobsTest, FinishAfterDeleteIsAnError) {
  const auto id = upload("walk").session.id;
  auto job = store_->claim_job();
  ASSERT_TRUE(store_->delete_session(id));
  EXPECT_THROW(store_->finish_job(*job, sample_result(2)), StoreError);
  EXPECT_EQ(store_->count_features("steps", ""), 0);
}

TEST_P(JobsTest, PushSessionLiveThenFinished) {
  NewSession s;
  s.format = "sensorlogger-push";
  s.device_id = "phone";
  s.client_id = "sl-1";
  s.status = SessionStatus::live;
  const auto m1 = store_->put_raw(R"({"messageId":1})");
  s.raw = m1;
  const auto created = store_->create_session(s);
  ASSERT_EQ(created.outcome, CreateOutcome::created);
  const auto id = created.session.id;
  EXPECT_EQ(store_->job_counts().queued, 0);  // no job while live
  EXPECT_EQ(store_->create_session(s).outcome, CreateOutcome::existing);

  EXPECT_TRUE(store_->add_push_message(id, {1, m1}));
  EXPECT_FALSE(store_->add_push_message(id, {1, m1}));  // a repeat
  EXPECT_TRUE(store_->add_push_message(id, {2, store_->put_raw(R"({"messageId":2})")}));
  const auto messages = store_->push_messages(id);
  ASSERT_EQ(messages.size(), 2u);
  EXPECT_EQ(messages[1].message_id, 2);
  EXPECT_THROW(store_->add_push_message("missing", {1, m1}), StoreError);

  const auto live = store_->live_session("phone", "sl-1", "");
  ASSERT_TRUE(live);
  EXPECT_EQ(live->id, id);
  EXPECT_FALSE(store_->live_session("other-phone", "sl-1", ""));

  auto partial = sample_result(3);
  partial.trajectory.mode = "realtime";
  store_->store_partial(id, partial);
  EXPECT_EQ(store_->session(id)->status, SessionStatus::live);
  EXPECT_EQ(store_->count_features("steps", id), 3);
  store_->store_partial(id, sample_result(6));
  EXPECT_EQ(store_->count_features("steps", id), 6);

  EXPECT_TRUE(store_->idle_live_sessions(3600).empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(store_->idle_live_sessions(0.01), std::vector<std::string>{id});

  EXPECT_TRUE(store_->close_push(id));
  EXPECT_FALSE(store_->close_push(id));
  EXPECT_TRUE(store_->idle_live_sessions(0).empty());
  auto job = store_->claim_job();
  ASSERT_TRUE(job);
  EXPECT_EQ(to_string(job->kind), "finish");
  store_->finish_job(*job, sample_result(8));
  EXPECT_EQ(store_->session(id)->status, SessionStatus::done);
  EXPECT_EQ(store_->count_features("steps", id), 8);
}

TRAVERSE_ON_EVERY_STORE(JobsTest);

}  // namespace
}  // namespace traverse::db::testing
