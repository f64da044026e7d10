// What a zip archive may cost (issue 26, finding 7): entries sharing bytes are refused when the
// archive is opened, reads are charged to a budget of inflated bytes, and files the
// reconstruction does not read are not inflated.
#include <gtest/gtest.h>

#include "api/sensorlogger.hpp"
#include "api/zip_reader.hpp"
#include "api/zip_writer.hpp"
#include "tests/unit/api_parse_error_of.hpp"
#include "tests/unit/api_zip_bytes.hpp"

using traverse::api::InflateBudget;
using traverse::api::ZipReader;
using traverse::api::ZipWriter;
using traverse::test::parse_error_of;
using traverse::test::put16;
using traverse::test::put32;
using traverse::test::u32;

namespace {

std::string csv_lines(int n) {
  std::string s = "time,x,y,z\n";
  for (int i = 0; i < n; ++i)
    s += std::to_string(1610458369552987400LL + i * 10'000'000LL) + ",0.1,0.2,9.8\n";
  return s;
}

// The archive of one entry, its central directory entry repeated `copies` times under other
// names: every copy points at the one local header and deflate stream.
std::string shared_stream_archive(int copies) {
  ZipWriter w;
  w.add("w/TotalAcceleration.csv", csv_lines(2000));
  const std::string one = w.finish();
  const std::size_t end = one.size() - 22;
  const std::size_t cd = u32(one, end + 16), cd_size = u32(one, end + 12);
  const std::string entry = one.substr(cd, cd_size);  // 46 bytes and the name
  std::string out = one.substr(0, cd), dir;
  for (int i = 0; i < copies; ++i) {
    const std::string name = "w/copy" + std::to_string(i) + ".csv";
    std::string e = entry.substr(0, 46) + name;
    put16(e, 28, static_cast<std::uint32_t>(name.size()));
    dir += e;
  }
  std::string eocd = one.substr(end);
  put16(eocd, 8, static_cast<std::uint32_t>(copies));
  put16(eocd, 10, static_cast<std::uint32_t>(copies));
  put32(eocd, 12, static_cast<std::uint32_t>(dir.size()));
  put32(eocd, 16, static_cast<std::uint32_t>(cd));
  return out + dir + eocd;
}

}  // namespace

TEST(ZipLimits, EntriesSharingOneStreamAreRefusedBeforeAnyInflating) {
  const std::string bytes = shared_stream_archive(1000);
  // libzip gives no entry's offset: the second entry is where the headers and data named so far
  // (30 bytes, the directory's 11-byte name and the stream, twice) outgrow the bytes before the
  // directory (one local header, its 23-byte name and the stream).
  const std::uint32_t stream = u32(bytes, 18);
  EXPECT_EQ(parse_error_of([&] { ZipReader zip(bytes); }),
            "zip entry \"w/copy1.csv\": zip archive: the local headers and data of the 2 entries "
            "up to this one take at least " +
                std::to_string(2 * (30 + 11 + stream)) + " bytes, more than the " +
                std::to_string(30 + 23 + stream) +
                " bytes the archive holds before its central directory: entries share bytes (with "
                "each other or with the directory); expected every entry to have a header and "
                "data of its own");
  // One entry alone is a good archive.
  EXPECT_EQ(ZipReader(shared_stream_archive(1)).entries().size(), 1u);
  const std::string why = parse_error_of([&] { traverse::api::parse_sensorlogger_zip(bytes); });
  EXPECT_NE(why.find("share bytes"), std::string::npos) << why;
}

TEST(ZipLimits, DataRunningIntoTheCentralDirectoryIsRefused) {
  ZipWriter w;
  w.add("w/a.csv", "time,x\n1,2\n", ZipWriter::Method::stored);
  std::string bytes = w.finish();
  const std::size_t cd = u32(bytes, bytes.size() - 22 + 16);
  put32(bytes, cd + 20, u32(bytes, cd + 20) + 10);  // compressed size: 10 bytes into the directory
  // 30 bytes of local header, the 7-byte name and the 11 bytes of data are what lie before the
  // directory; the entry claims 10 more.
  ASSERT_EQ(cd, 48u);
  EXPECT_EQ(parse_error_of([&] { ZipReader zip(bytes); }),
            "zip entry \"w/a.csv\": zip archive: the entry's local header and data take at least "
            "58 bytes, more than the 48 bytes the archive holds before its central directory: "
            "they overlap the central directory or run past the end of the input; expected them "
            "apart from it");
}

TEST(ZipLimits, ReadsAreChargedToTheArchivesBudget) {
  ZipWriter w;
  const std::string text(100'000, 'x');
  w.add("a.txt", text);
  w.add("b.txt", text);
  const std::string bytes = w.finish();
  const ZipReader zip(bytes, std::uint64_t{1} << 30, InflateBudget{150'000, "a test's"});
  EXPECT_EQ(zip.read(zip.entries()[0]), text);
  EXPECT_EQ(zip.inflated(), 100'000u);
  EXPECT_EQ(parse_error_of([&] { zip.read(zip.entries()[1]); }),
            "zip entry \"b.txt\": zip archive: the entry inflates to 100000 bytes, which with the "
            "100000 bytes inflated before it passes the archive's budget of 150000 inflated bytes "
            "(a test's); expected an export whose sensor files inflate to at most that");
  // Without a budget, as the CLI reads a local file, both are read.
  const ZipReader free(bytes);
  EXPECT_EQ(free.read(free.entries()[1]), text);
}

TEST(ZipLimits, TheBudgetCoversTheSensorFilesOfAnExport) {
  ZipWriter w;
  w.add("w/TotalAcceleration.csv", csv_lines(2000));
  w.add("w/Gyroscope.csv", csv_lines(2000));
  const std::string bytes = w.finish();
  const InflateBudget budget{csv_lines(2000).size() + 10, "4 times --max-upload-mb"};
  const std::string why =
      parse_error_of([&] { traverse::api::parse_sensorlogger_zip(bytes, budget); });
  // Read in the directory's order: the first fits, the second would pass the budget.
  EXPECT_NE(why.find("zip entry \"w/Gyroscope.csv\": zip archive: the entry inflates to"),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("(4 times --max-upload-mb)"), std::string::npos) << why;
  EXPECT_EQ(traverse::api::parse_sensorlogger_zip(bytes, {2 * csv_lines(2000).size(), ""})
                .session.accelerometer.size(),
            2000u);
}

TEST(ZipLimits, FilesNotReadAreNotInflated) {
  ZipWriter w;
  w.add("w/TotalAcceleration.csv", csv_lines(50));
  w.add("w/Orientation.csv", csv_lines(5000));
  w.add("w/Microphone.mp4", std::string(3000, 'm'));
  std::string bytes = w.finish();
  // Damage the unread entries' deflate streams: reading them would fail.
  for (const char* name : {"w/Orientation.csv", "w/Microphone.mp4"}) {
    const std::size_t data = traverse::test::data_offset(bytes, name);
    ASSERT_NE(data, std::string::npos) << name;
    for (std::size_t k = 0; k < 8; ++k) bytes[data + 4 + k] = '\xff';
  }
  // A budget that only the sensor file fits: what is not read is not charged either.
  const auto p =
      traverse::api::parse_sensorlogger_zip(bytes, {csv_lines(50).size(), "exactly one file"});
  EXPECT_EQ(p.session.accelerometer.size(), 50u);
  const std::string note = "not used: w/Microphone.mp4, w/Orientation.csv (" +
                           std::to_string(csv_lines(5000).size()) + " bytes)";
  EXPECT_NE(std::find(p.notes.begin(), p.notes.end(), note), p.notes.end()) << p.notes.back();
}
