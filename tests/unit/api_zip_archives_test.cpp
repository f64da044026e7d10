// Archives written by another tool (Python's zipfile module), for what ZipWriter never writes:
// data descriptors, ZIP64 records, extra fields and comments; and what the reader must refuse in
// them: a CRC that does not match, an entry inflating past its declared size, a bomb of many
// small streams that inflate to far more than the budget.
#include <gtest/gtest.h>

#include "api/zip_reader.hpp"
#include "tests/unit/api_parse_error_of.hpp"
#include "tests/unit/api_zip_bytes.hpp"

using traverse::api::InflateBudget;
using traverse::api::ZipReader;
using traverse::test::parse_error_of;
using traverse::test::python_zip;
using traverse::test::u16;
using traverse::test::u32;

namespace {

// The central directory's offset, from the end record (archives without a comment).
std::size_t directory(std::string_view zip) {
  return u32(zip, zip.size() - 22 + 16);
}

}  // namespace

TEST(ZipArchives, DataDescriptorsAreRead) {
  // Written to a stream that cannot seek, zipfile puts sizes and CRC after the data.
  const std::string bytes = python_zip(R"(
class Stream(io.RawIOBase):
    def __init__(self): self.data = bytearray()
    def writable(self): return True
    def write(self, b): self.data += b; return len(b)
s = Stream()
with zipfile.ZipFile(s, 'w', zipfile.ZIP_DEFLATED) as z:
    z.writestr('walk/Accelerometer.csv', b'time,x,y,z\n' + b'1,0.1,0.2,9.8\n' * 5000)
    z.writestr('walk/Metadata.csv', b'version\n2\n', compress_type=zipfile.ZIP_STORED)
open(out, 'wb').write(s.data)
)");
  ASSERT_FALSE(bytes.empty()) << "/usr/bin/python3 could not write the archive";
  ASSERT_EQ(bytes.substr(0, 4), "PK\x03\x04");
  EXPECT_EQ(u16(bytes, 6) & 8, 8) << "no data descriptor: the fixture tests nothing";
  EXPECT_EQ(u32(bytes, 14), 0u);  // the local header's CRC, deferred to the descriptor
  const ZipReader zip(bytes);
  ASSERT_EQ(zip.entries().size(), 2u);
  EXPECT_EQ(zip.read(zip.entries()[0]).size(), 11 + 5000u * 14);
  EXPECT_EQ(zip.read(zip.entries()[1]), "version\n2\n");
  // As macOS's Archive Utility writes it: the compressed size in the local header too (which
  // libzip's stricter ZIP_CHECKCONS refuses).
  std::string mac = bytes;
  traverse::test::put32(mac, 18, static_cast<std::uint32_t>(zip.entries()[0].compressed_size));
  const ZipReader mac_zip(mac);
  EXPECT_EQ(mac_zip.read(mac_zip.entries()[0]), zip.read(zip.entries()[0]));
}

TEST(ZipArchives, Zip64RecordsAreRead) {
  // More entries than the end record can count: the ZIP64 end record gives the number. The
  // first entry also has its sizes in a ZIP64 extra field.
  const std::string bytes = python_zip(R"(
with zipfile.ZipFile(out, 'w') as z:
    with z.open('big.csv', 'w', force_zip64=True) as f: f.write(b'a,b\n' * 1000)
    for i in range(70000): z.writestr('f/%05d' % i, b'%d' % i)
)");
  ASSERT_FALSE(bytes.empty()) << "/usr/bin/python3 could not write the archive";
  EXPECT_NE(bytes.find("PK\x06\x06"), std::string::npos) << "no ZIP64 end record";
  EXPECT_EQ(u16(bytes, bytes.size() - 22 + 10), 0xffff);  // the end record's count: see ZIP64
  const ZipReader zip(bytes);
  ASSERT_EQ(zip.entries().size(), 70001u);
  EXPECT_EQ(zip.read(zip.entries()[0]).size(), 4000u);
  EXPECT_EQ(zip.entries().back().name, "f/69999");
  EXPECT_EQ(zip.read(zip.entries().back()), "69999");
}

TEST(ZipArchives, ExtraFieldsAndCommentsLeaveRoomForTheEntries) {
  // The entries' bytes are bounded by what the directory, its extra fields and the comments
  // leave: counted right, a tightly packed archive full of them is accepted.
  const std::string bytes = python_zip(R"(
with zipfile.ZipFile(out, 'w', zipfile.ZIP_DEFLATED) as z:
    for i in range(20):
        info = zipfile.ZipInfo('walk/file%02d.csv' % i)
        info.extra = struct.pack('<HH', 0xcafe, 3000) + bytes(3000)
        info.comment = b'c' * 500
        z.writestr(info, b'1,2,3\n' * (100 * i))
    z.comment = b'x' * 60000
)");
  ASSERT_FALSE(bytes.empty()) << "/usr/bin/python3 could not write the archive";
  const ZipReader zip(bytes);
  ASSERT_EQ(zip.entries().size(), 20u);
  EXPECT_EQ(zip.read(zip.entries()[19]).size(), 6u * 1900);
}

TEST(ZipArchives, ADeflatedEntryWhoseCrcDoesNotMatchIsRefused) {
  // The data inflates cleanly; only the CRC-32, in the local header and the directory, is off.
  const std::string bytes = python_zip(R"(
b = io.BytesIO()
with zipfile.ZipFile(b, 'w', zipfile.ZIP_DEFLATED) as z:
    z.writestr('walk/Gyroscope.csv', b'time,x,y,z\n' + b'1,0.1,0.2,0.3\n' * 2000)
data = bytearray(b.getvalue())
cd = struct.unpack_from('<I', data, len(data) - 6)[0]
for at in (14, cd + 16): struct.pack_into('<I', data, at, struct.unpack_from('<I', data, at)[0] ^ 1)
open(out, 'wb').write(data)
)");
  ASSERT_FALSE(bytes.empty()) << "/usr/bin/python3 could not write the archive";
  const ZipReader zip(bytes);
  EXPECT_EQ(parse_error_of([&] { zip.read(zip.entries()[0]); }),
            "zip entry \"walk/Gyroscope.csv\": zip archive: corrupt: CRC-32 mismatch (the entry's "
            "data is damaged)");
}

TEST(ZipArchives, AnEntryIsReadNoFurtherThanItsDeclaredSize) {
  // A megabyte of zeros whose directory says 1000 bytes (and a budget of exactly that): the
  // read stops there instead of trusting the stream.
  const std::string bytes = python_zip(R"(
b = io.BytesIO()
with zipfile.ZipFile(b, 'w', zipfile.ZIP_DEFLATED) as z:
    z.writestr('walk/Barometer.csv', bytes(1 << 20))
    z.writestr('walk/Gravity.csv', bytes(1 << 20))
data = bytearray(b.getvalue())
cd = struct.unpack_from('<I', data, len(data) - 6)[0]
struct.pack_into('<I', data, 22, 1000)
struct.pack_into('<I', data, cd + 24, 1000)
open(out, 'wb').write(data)
)");
  ASSERT_FALSE(bytes.empty()) << "/usr/bin/python3 could not write the archive";
  const ZipReader zip(bytes, ZipReader::kMaxEntryBytes, InflateBudget{1000, "a test's"});
  EXPECT_EQ(zip.entries()[0].uncompressed_size, 1000u);
  EXPECT_EQ(parse_error_of([&] { zip.read(zip.entries()[0]); }),
            "zip entry \"walk/Barometer.csv\": zip archive: corrupt: the deflate stream inflates "
            "past the declared 1000 bytes");
  EXPECT_EQ(zip.inflated(), 1000u);
  // One declaring more than its stream holds ends short of it.
  const std::string gravity_len = std::to_string(1 << 20);
  std::string shorter = bytes;
  const std::size_t second = directory(bytes) + 46 + u16(bytes, directory(bytes) + 28);
  traverse::test::put32(shorter, second + 24, (1 << 20) + 5);
  EXPECT_EQ(
      parse_error_of([&] {
        const ZipReader z(shorter);
        z.read(z.entries()[1]);
      }),
      "zip entry \"walk/Gravity.csv\": zip archive: truncated: the deflate stream ends after " +
          gravity_len + " of " + std::to_string((1 << 20) + 5) + " bytes");
}

TEST(ZipArchives, ABombOfManyStreamsStaysWithinTheBudget) {
  // 64 entries of a mebibyte of zeros each: 64 MiB from an archive of about 70 kB. With a
  // budget of 5.5 MiB, five are read and the sixth is refused before it is inflated.
  const std::string bytes = python_zip(R"(
with zipfile.ZipFile(out, 'w', zipfile.ZIP_DEFLATED) as z:
    for i in range(64): z.writestr('bomb/%02d.csv' % i, bytes(1 << 20))
)");
  ASSERT_FALSE(bytes.empty()) << "/usr/bin/python3 could not write the archive";
  EXPECT_LT(bytes.size(), 100'000u);
  const std::uint64_t mib = 1 << 20;
  const ZipReader zip(bytes, ZipReader::kMaxEntryBytes, InflateBudget{mib * 11 / 2, "a test's"});
  std::size_t read = 0;
  const std::string why = parse_error_of([&] {
    for (const auto& e : zip.entries()) read += zip.read(e).size();
  });
  EXPECT_EQ(read, 5 * mib);
  EXPECT_EQ(zip.inflated(), 5 * mib);
  EXPECT_EQ(why,
            "zip entry \"bomb/05.csv\": zip archive: the entry inflates to 1048576 bytes, "
            "which with the 5242880 bytes inflated before it passes the archive's budget of "
            "5767168 inflated bytes (a test's); expected an export whose sensor files "
            "inflate to at most that");
  // And an entry over the per-entry limit is refused whatever the budget.
  const ZipReader small(bytes, mib - 1);
  EXPECT_EQ(parse_error_of([&] { small.read(small.entries()[0]); }),
            "zip entry \"bomb/00.csv\": zip archive: the entry inflates to 1048576 bytes, more "
            "than the limit of 1048575");
}
