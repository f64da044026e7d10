#include <gtest/gtest.h>

#include <vector>

#include <thread>

#include <mutex>

#include <atomic>

#include "db_fixture.hpp"

namespace traverse::db::testing {
namespace {

using AccountsTest = StoreTest;

TEST_P(AccountsTest, TokensAreStoredHashedOnly) {
  const std::string token = "tvs_Secret0123456789abcdefXYZ";
  const auto rec = store_->create_token(token, "field-phone", Role::device);
  EXPECT_FALSE(rec.id.empty());
  EXPECT_EQ(rec.role, Role::device);
  const auto found = store_->find_token(token);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->name, "field-phone");
  EXPECT_FALSE(store_->find_token(token + "x"));
  EXPECT_FALSE(store_->find_token(""));
  EXPECT_EQ(sql_one("SELECT sha256 FROM tokens"), sha256_hex(token));
  store_.reset();
  std::string everything;
  if (postgres())
    everything = sql_one("SELECT string_agg(t::text, ' ') FROM tokens t");
  else
    for (const auto& e : std::filesystem::directory_iterator(dir_))
      if (e.is_regular_file()) everything += slurp(e.path());
  EXPECT_EQ(everything.find(token), std::string::npos);
  EXPECT_NE(everything.find(sha256_hex(token)), std::string::npos);  // the scan saw the table
}

TEST_P(AccountsTest, NamesAreUniqueAndRevokeByIdOrName) {
  const auto a = store_->create_token("token-aaaaaaaaaaaaaaaa", "admin", Role::admin);
  store_->create_token("token-bbbbbbbbbbbbbbbb", "reader", Role::reader);
  EXPECT_THROW(store_->create_token("token-cccccccccccccccc", "admin", Role::admin), StoreError);
  EXPECT_THROW(store_->create_token("token-aaaaaaaaaaaaaaaa", "again", Role::admin), StoreError);
  EXPECT_EQ(store_->count_tokens(Role::admin), 1);
  EXPECT_EQ(store_->tokens().size(), 2u);

  EXPECT_TRUE(store_->revoke_token(a.id));
  EXPECT_FALSE(store_->find_token("token-aaaaaaaaaaaaaaaa"));
  EXPECT_EQ(store_->count_tokens(Role::admin), 0);
  EXPECT_TRUE(store_->revoke_token("reader"));
  EXPECT_FALSE(store_->revoke_token("nobody"));
  for (const auto& t : store_->tokens()) EXPECT_TRUE(t.revoked) << t.name;
}

TEST_P(AccountsTest, SubjectsAndDevices) {
  EXPECT_FALSE(store_->subject("ann"));
  SubjectRecord s;
  s.id = "ann";
  s.height_m = 1.7;
  s.step_a_m = 0.3;
  s.step_b_m_per_hz = 0.2;
  s.sessions_learnt = 2;
  store_->put_subject(s);
  s.sessions_learnt = 3;
  store_->put_subject(s);
  const auto back = store_->subject("ann");
  ASSERT_TRUE(back);
  EXPECT_DOUBLE_EQ(*back->height_m, 1.7);
  EXPECT_FALSE(back->leg_length_m);
  EXPECT_EQ(back->sessions_learnt, 3);
  EXPECT_FALSE(back->updated_at.empty());

  DeviceRecord d;
  d.id = "belt-7";
  d.model = "NavBelt";
  d.placement = "belt";
  d.calibration_json = R"({"mag":[1,2,3]})";
  store_->touch_device(d);
  DeviceRecord bare;
  bare.id = "belt-7";  // a later upload that says nothing more
  store_->touch_device(bare);
  const auto dev = store_->device("belt-7");
  ASSERT_TRUE(dev);
  EXPECT_EQ(dev->model, "NavBelt");
  EXPECT_EQ(dev->calibration_json, R"({"mag":[1,2,3]})");
  EXPECT_FALSE(dev->last_seen.empty());
  EXPECT_FALSE(store_->device("other"));
}

TEST_P(AccountsTest, ANameRacingToTwoStoresIsCreatedOnceAndTheOthersToldWhy) {
  auto other = open_store(spec_);  // another server on the same store
  std::atomic<int> created{0};
  std::mutex m;
  std::vector<std::string> refusals;
  std::vector<std::thread> racing;
  for (int i = 0; i < 8; ++i)
    racing.emplace_back([&, i] {
      try {
        (i % 2 ? *other : *store_)
            .create_token("tvs_racing_token_" + std::to_string(i) + "_0123456789", "phone-9",
                          Role::device);
        ++created;
      } catch (const StoreError& e) {
        std::lock_guard lock(m);
        refusals.push_back(e.what());
      }
    });
  for (auto& t : racing) t.join();
  EXPECT_EQ(created.load(), 1);
  for (const auto& why : refusals) EXPECT_EQ(why, "a token named 'phone-9' already exists");
}

TRAVERSE_ON_EVERY_STORE(AccountsTest);

}  // namespace
}  // namespace traverse::db::testing
