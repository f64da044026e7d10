#include <gtest/gtest.h>

#include "api/zip_reader.hpp"
#include "api/zip_writer.hpp"
#include "tests/unit/api_zip_bytes.hpp"

using traverse::api::ParseError;
using traverse::api::ZipReader;
using traverse::api::ZipWriter;

namespace {

std::string sample_archive() {
  ZipWriter w;
  std::string big;
  for (int i = 0; i < 5000; ++i) big += "1610458369552987400,0.1,0.2,0.3\n";
  w.add("walk/Accelerometer.csv", big);
  w.add("walk/Metadata.csv", "version,platform\n2,ios\n", ZipWriter::Method::stored);
  w.add("walk/empty.txt", "");
  return w.finish();
}

std::string error_of(std::string_view bytes) {
  try {
    const ZipReader zip(bytes);
    for (const auto& e : zip.entries()) zip.read(e);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(ZipArchive, WritesAndReadsBack) {
  const std::string bytes = sample_archive();
  const ZipReader zip(bytes);
  ASSERT_EQ(zip.entries().size(), 3u);
  EXPECT_EQ(zip.entries()[0].name, "walk/Accelerometer.csv");
  EXPECT_EQ(zip.entries()[0].method, 8);
  EXPECT_LT(zip.entries()[0].compressed_size, zip.entries()[0].uncompressed_size / 10);
  EXPECT_EQ(zip.read(zip.entries()[0]).size(), 5000u * 32);
  EXPECT_EQ(zip.entries()[1].method, 0);
  EXPECT_EQ(zip.read(zip.entries()[1]), "version,platform\n2,ios\n");
  EXPECT_EQ(zip.read(zip.entries()[2]), "");
  EXPECT_TRUE(traverse::api::looks_like_zip(bytes));
}

TEST(ZipArchive, EmptyArchive) {
  const std::string bytes = ZipWriter().finish();
  EXPECT_EQ(bytes.size(), 22u);
  EXPECT_TRUE(ZipReader(bytes).entries().empty());
}

TEST(ZipArchive, EveryTruncationIsAParseError) {
  const std::string bytes = sample_archive();
  // Cut anywhere: never a crash, always a ParseError naming the zip archive.
  for (std::size_t n = 0; n < bytes.size(); n += 7) {
    const std::string what = error_of(std::string_view(bytes).substr(0, n));
    EXPECT_TRUE(what.find("zip archive: ") != std::string::npos) << n << ": " << what;
  }
  EXPECT_EQ(error_of(std::string_view(bytes).substr(0, 100)),
            "zip archive: truncated or corrupt: no end-of-central-directory record in the last 100 "
            "bytes (the archive was cut short?)");
}

TEST(ZipArchive, DamagedDataFailsTheCrc) {
  std::string bytes = sample_archive();
  const std::size_t meta = traverse::test::data_offset(bytes, "walk/Metadata.csv");
  ASSERT_EQ(bytes.substr(meta, 16), "version,platform");
  bytes[meta + 3] ^= 0x20;  // stored: flip one byte of its data
  EXPECT_EQ(error_of(bytes),
            "zip entry \"walk/Metadata.csv\": zip archive: corrupt: CRC-32 mismatch (the entry's "
            "data is damaged)");
}

TEST(ZipArchive, DamagedDeflateStreamIsAParseError) {
  std::string bytes = sample_archive();
  const std::size_t acc = traverse::test::data_offset(bytes, "walk/Accelerometer.csv");
  ASSERT_NE(acc, std::string::npos);
  for (std::size_t i = 0; i < 40; ++i) bytes[acc + 10 + i] = '\xff';
  EXPECT_NE(error_of(bytes).find("zip entry \"walk/Accelerometer.csv\": zip archive: "),
            std::string::npos);
}

TEST(ZipArchive, RefusesWhatItCannotRead) {
  std::string bytes = sample_archive();
  const ZipReader zip(bytes);
  // Method 12 (bzip2) in the central directory entry of the first file.
  std::size_t cd = 0;  // the central directory's offset, from the end record
  for (int i = 3; i >= 0; --i)
    cd = cd << 8 | static_cast<unsigned char>(bytes[bytes.size() - 6 + i]);
  ASSERT_EQ(bytes.substr(cd, 4), std::string("PK\x01\x02", 4));
  bytes[cd + 10] = 12;
  EXPECT_EQ(error_of(bytes),
            "zip entry \"walk/Accelerometer.csv\": zip archive: compression method 12 (bzip2) is "
            "not supported; expected stored (0) or deflate (8)");
  // A directory claiming more than deflate can give is refused before allocating.
  std::string bomb = sample_archive();
  bomb[cd + 24 + 3] = 0x7f;  // uncompressed size of the first entry: ~2 GiB
  EXPECT_NE(error_of(bomb).find("compressed bytes cannot inflate to"), std::string::npos);
  EXPECT_EQ(error_of("PK\x05\x06 not really"),
            "zip archive: truncated: 15 bytes cannot hold the end-of-central-directory record "
            "(22 bytes)");
}
