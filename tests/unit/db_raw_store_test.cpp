#include <gtest/gtest.h>

#include <fstream>

#include "db_fixture.hpp"

namespace traverse::db::testing {
namespace {

using RawStoreTest = StoreTest;

TEST_P(RawStoreTest, RoundTripIsByteForByteIncludingZeros) {
  std::string bytes("a\0b\0\0\xff\x01 end", 11);
  bytes += std::string(100000, '\0');
  const auto ref = store_->put_raw(bytes);
  EXPECT_EQ(ref.bytes, static_cast<std::int64_t>(bytes.size()));
  EXPECT_EQ(ref.sha256, sha256_hex(bytes));
  EXPECT_EQ(store_->read_raw(ref.sha256), bytes);
  EXPECT_EQ(stored_raw(ref.sha256), bytes);
}

TEST_P(RawStoreTest, KnownDigest) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST_P(RawStoreTest, SameBytesTwiceStoredOnceWithoutTempFiles) {
  const auto a = store_->put_raw("same bytes");
  const auto b = store_->put_raw("same bytes");
  EXPECT_EQ(a.sha256, b.sha256);
  EXPECT_EQ(stored_raw_count(), 1);
}

TEST_P(RawStoreTest, TruncatedFileIsRewritten) {
  if (postgres()) GTEST_SKIP() << "a file on disk; a raw_uploads row is committed whole";
  const auto ref = store_->put_raw("0123456789");
  const auto file = dir_ / "raw" / ref.sha256.substr(0, 2) / ref.sha256;
  std::filesystem::resize_file(file, 3);
  store_->put_raw("0123456789");
  EXPECT_EQ(store_->read_raw(ref.sha256), "0123456789");
}

TEST_P(RawStoreTest, MissingOrMalformedShaThrows) {
  EXPECT_THROW(store_->read_raw(sha256_hex("never stored")), StoreError);
  EXPECT_THROW(store_->read_raw("../../etc/passwd"), StoreError);
  EXPECT_THROW(store_->read_raw(std::string(64, 'G')), StoreError);
}

TEST_P(RawStoreTest, DropRawOnlyWhenUnreferenced) {
  const auto kept = upload("referenced").session.raw;
  const auto loose = store_->put_raw("refused upload");
  store_->drop_raw_if_unreferenced(kept.sha256);
  store_->drop_raw_if_unreferenced(loose.sha256);
  EXPECT_EQ(store_->read_raw(kept.sha256), "referenced");
  EXPECT_THROW(store_->read_raw(loose.sha256), StoreError);
}

TEST_P(RawStoreTest, AtStartUpUploadsWithoutASessionAndTemporariesGo) {
  // A crash between put_raw and create_session leaves a complete raw file nobody refers to, and
  // one during put_raw a temporary: neither was acknowledged.
  const auto kept = upload("referenced").session.raw;
  const auto cut = store_->put_raw("cut off before its session");
  const auto temp = dir_ / "raw" / ".upload.tmp-0123456789ab";
  if (postgres()) {
    // Instances share the database: an upload stored a moment ago may be another instance's,
    // between put_raw and its session. Only one older than any request is a crash's.
    const auto in_flight = store_->put_raw("another instance's upload, in flight");
    sql_one("UPDATE raw_uploads SET created_at = now() - interval '2 hours' WHERE sha256 = '" +
            cut.sha256 + "' RETURNING 1");
    EXPECT_EQ(store_->drop_unreferenced_raw(), 1);
    EXPECT_EQ(store_->read_raw(in_flight.sha256), "another instance's upload, in flight");
  } else {
    std::ofstream(temp) << "half";
    EXPECT_EQ(store_->drop_unreferenced_raw(), 1);
  }
  EXPECT_EQ(store_->read_raw(kept.sha256), "referenced");
  EXPECT_THROW(store_->read_raw(cut.sha256), StoreError);
  EXPECT_FALSE(std::filesystem::exists(temp));
  EXPECT_EQ(store_->drop_unreferenced_raw(), 0);
}

TRAVERSE_ON_EVERY_STORE(RawStoreTest);

}  // namespace
}  // namespace traverse::db::testing
