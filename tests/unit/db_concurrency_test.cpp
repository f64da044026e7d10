#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "db_fixture.hpp"

namespace traverse::db::testing {
namespace {

using ConcurrencyTest = StoreTest;

TEST_P(ConcurrencyTest, EveryJobIsClaimedExactlyOnce) {
  constexpr int kUploaders = 4, kPerUploader = 15, kWorkers = 3;
  constexpr int kTotal = kUploaders * kPerUploader;
  std::atomic<int> uploaded{0}, finished{0};
  std::mutex m;
  std::map<std::int64_t, int> claims;
  std::vector<std::thread> threads;
  for (int u = 0; u < kUploaders; ++u)
    threads.emplace_back([&, u] {
      for (int i = 0; i < kPerUploader; ++i) {
        const auto r = upload("upload " + std::to_string(u) + "/" + std::to_string(i));
        if (r.outcome == CreateOutcome::created) ++uploaded;
        store_->sessions({});  // readers run meanwhile
      }
    });
  for (int w = 0; w < kWorkers; ++w)
    threads.emplace_back([&] {
      while (finished.load() < kTotal) {
        auto job = store_->claim_job();
        if (!job) {
          std::this_thread::yield();
          continue;
        }
        {
          std::lock_guard lock(m);
          ++claims[job->id];
        }
        store_->finish_job(*job, sample_result(2));
        ++finished;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(uploaded.load(), kTotal);
  EXPECT_EQ(static_cast<int>(claims.size()), kTotal);
  for (const auto& [id, n] : claims) EXPECT_EQ(n, 1) << "job " << id;
  EXPECT_EQ(store_->job_counts().done, kTotal);
  EXPECT_EQ(store_->count_features("steps", ""), 2 * kTotal);
}

TEST_P(ConcurrencyTest, TheSameUploadRacingToTwoStoresMakesOneSession) {
  // Two opens of one store: two server processes on one data directory, or two instances on one
  // PostgreSQL database.
  auto other = open_store(spec_);
  std::atomic<int> created{0};
  std::mutex m;
  std::set<std::string> ids;
  std::vector<std::thread> racing;
  for (int i = 0; i < 20; ++i)
    racing.emplace_back([&, i] {
      Store& s = i % 2 ? *other : *store_;
      NewSession n;
      n.client_id = "retry-me";
      n.format = "native";
      n.device_id = "dev-1";
      n.raw = s.put_raw("the same walk, sent twenty times");
      const auto r = s.create_session(n);
      created += r.outcome == CreateOutcome::created;
      std::lock_guard lock(m);
      ids.insert(r.session.id);
    });
  for (auto& t : racing) t.join();
  EXPECT_EQ(created.load(), 1);
  EXPECT_EQ(ids.size(), 1u);
  EXPECT_EQ(store_->job_counts().queued, 1);
}

TRAVERSE_ON_EVERY_STORE(ConcurrencyTest);

}  // namespace
}  // namespace traverse::db::testing
