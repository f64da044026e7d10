// The zip layout (PKWARE APPNOTE): local headers and data, then the central directory, then the
// end-of-central-directory record (EOCD), which is found by scanning back from the end. Only
// the central directory is trusted for sizes (local headers may defer them to a descriptor).
#include "api/zip_reader.hpp"

#include <zlib.h>

#include <algorithm>
#include <limits>
#include <optional>

namespace traverse::api {
namespace {

constexpr std::uint32_t kLocalSig = 0x04034b50, kCentralSig = 0x02014b50, kEndSig = 0x06054b50,
                        kEnd64Sig = 0x06064b50, kEnd64LocatorSig = 0x07064b50;
constexpr std::size_t kEndSize = 22, kCentralSize = 46, kLocalSize = 30;

[[noreturn]] void fail(std::string detail, std::optional<std::size_t> offset = std::nullopt,
                       std::string entry = {}) {
  ParseLocation where;
  where.byte_offset = offset;
  if (!entry.empty()) where.field = "zip entry \"" + entry + "\"";
  throw ParseError(std::move(where), "zip archive: " + std::move(detail));
}

std::uint64_t le(std::string_view b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

// Bounds-checked little-endian reads at an offset into the archive.
class Cursor {
 public:
  Cursor(std::string_view b, std::size_t at, std::size_t need, const char* what) : b_(b), at_(at) {
    if (at > b.size() || need > b.size() - at)
      fail(std::string("truncated: the ") + what + " at byte " + std::to_string(at) +
               " runs past the end of the input (" + std::to_string(b.size()) + " bytes)",
           at);
  }
  std::uint16_t u16(std::size_t off) const {
    return static_cast<std::uint16_t>(le(b_, at_ + off, 2));
  }
  std::uint32_t u32(std::size_t off) const {
    return static_cast<std::uint32_t>(le(b_, at_ + off, 4));
  }
  std::uint64_t u64(std::size_t off) const { return le(b_, at_ + off, 8); }

 private:
  std::string_view b_;
  std::size_t at_;
};

std::string method_name(std::uint16_t m) {
  switch (m) {
    case 9:
      return " (deflate64)";
    case 12:
      return " (bzip2)";
    case 14:
      return " (LZMA)";
    case 93:
      return " (zstd)";
    case 95:
      return " (xz)";
    default:
      return "";
  }
}

// Where an entry's data starts: after its local header, whose name and extra field lengths may
// differ from the central directory's. Throws ParseError naming the entry when the header is
// missing or the data runs past the input.
std::size_t data_offset(std::string_view bytes, const ZipEntry& e) {
  if (e.local_header_offset > bytes.size())
    fail("truncated: the entry's local header lies past the end of the input", std::nullopt,
         e.name);
  const auto at_local = static_cast<std::size_t>(e.local_header_offset);
  const Cursor local(bytes, at_local, kLocalSize, "local file header");
  if (local.u32(0) != kLocalSig) fail("corrupt: bad local header signature", at_local, e.name);
  const std::size_t data_at = at_local + kLocalSize + local.u16(26) + local.u16(28);
  if (data_at > bytes.size() || e.compressed_size > bytes.size() - data_at)
    fail("truncated: the entry's " + std::to_string(e.compressed_size) +
             " compressed bytes run past the end of the input",
         at_local, e.name);
  return data_at;
}

// Each entry's bytes (local header through compressed data) must be its own: entries sharing a
// deflate stream cost one inflation each for a single copy of the bytes (a 258 kB archive of
// 1,000 entries naming one 200 MB stream took 13 minutes of CPU), and data inside the central
// directory is not data. Data descriptors lie in the gaps between spans and are not checked.
void check_disjoint(std::string_view bytes, const std::vector<ZipEntry>& entries,
                    std::uint64_t cd_offset, std::uint64_t cd_size) {
  struct Span {
    std::uint64_t begin, end;
    const ZipEntry* entry;
  };
  std::vector<Span> spans;
  spans.reserve(entries.size());
  for (const auto& e : entries)
    spans.push_back({e.local_header_offset, data_offset(bytes, e) + e.compressed_size, &e});
  // Stable: entries at one offset are named in the directory's order.
  std::stable_sort(spans.begin(), spans.end(),
                   [](const Span& a, const Span& b) { return a.begin < b.begin; });
  const auto range = [](std::uint64_t b, std::uint64_t e) {
    return "bytes " + std::to_string(b) + " to " + std::to_string(e);
  };
  for (std::size_t k = 0; k < spans.size(); ++k) {
    const Span& s = spans[k];
    if (k > 0 && s.begin < spans[k - 1].end) {
      const Span& p = spans[k - 1];
      fail("entries \"" + p.entry->name + "\" and \"" + s.entry->name +
               "\" share bytes: this entry's local header, at byte " + std::to_string(s.begin) +
               ", lies inside the other's header and data (" + range(p.begin, p.end) +
               "); expected every entry to have a header and data of its own",
           static_cast<std::size_t>(s.begin), s.entry->name);
    }
    if (s.begin < cd_offset + cd_size && s.end > cd_offset)
      fail("the entry's header and data (" + range(s.begin, s.end) +
               ") overlap the central directory (" + range(cd_offset, cd_offset + cd_size) +
               "); expected them apart from it",
           static_cast<std::size_t>(s.begin), s.entry->name);
  }
}

}  // namespace

bool looks_like_zip(std::string_view bytes) {
  return bytes.starts_with("PK\x03\x04") || bytes.starts_with("PK\x05\x06");
}

ZipReader::ZipReader(std::string_view bytes, std::uint64_t max_entry_bytes, InflateBudget budget)
    : bytes_(bytes), max_entry_bytes_(max_entry_bytes), budget_(std::move(budget)) {
  if (bytes.size() < kEndSize)
    fail("truncated: " + std::to_string(bytes.size()) +
         " bytes cannot hold the end-of-central-directory record (22 bytes)");
  // The EOCD is the last 22 bytes plus a comment of up to 65535 bytes.
  std::size_t end = std::string_view::npos;
  const std::size_t lowest =
      bytes.size() >= kEndSize + 0xffff ? bytes.size() - kEndSize - 0xffff : 0;
  for (std::size_t at = bytes.size() - kEndSize + 1; at-- > lowest;) {
    if (le(bytes, at, 4) == kEndSig && at + kEndSize + le(bytes, at + 20, 2) == bytes.size()) {
      end = at;
      break;
    }
  }
  if (end == std::string_view::npos)
    fail("truncated or corrupt: no end-of-central-directory record in the last " +
         std::to_string(bytes.size() - lowest) + " bytes (the archive was cut short?)");
  const Cursor eocd(bytes, end, kEndSize, "end-of-central-directory record");
  if (eocd.u16(4) != 0 || eocd.u16(6) != 0)
    fail("multi-disk (split) archives are not supported", end);
  std::uint64_t count = eocd.u16(10), cd_size = eocd.u32(12), cd_offset = eocd.u32(16);
  if (count == 0xffff || cd_size == 0xffffffff || cd_offset == 0xffffffff) {
    // ZIP64: a locator right before the EOCD points at the 64-bit record.
    if (end < 20 || le(bytes, end - 20, 4) != kEnd64LocatorSig)
      fail("the end-of-central-directory record asks for ZIP64 but there is no ZIP64 locator", end);
    const std::uint64_t at64 = le(bytes, end - 20 + 8, 8);
    if (at64 > bytes.size()) fail("the ZIP64 end record lies past the end of the input", end - 20);
    const Cursor e64(bytes, static_cast<std::size_t>(at64), 56, "ZIP64 end record");
    if (e64.u32(0) != kEnd64Sig) fail("no ZIP64 end record where the locator points", at64);
    count = e64.u64(32);
    cd_size = e64.u64(40);
    cd_offset = e64.u64(48);
  }
  if (cd_offset > bytes.size() || cd_size > bytes.size() - cd_offset)
    fail("truncated: the central directory (" + std::to_string(cd_size) + " bytes at " +
             std::to_string(cd_offset) + ") lies outside the input (" +
             std::to_string(bytes.size()) + " bytes)",
         end);
  if (count > cd_size / kCentralSize)
    fail("corrupt: " + std::to_string(count) + " entries cannot fit in a central directory of " +
             std::to_string(cd_size) + " bytes",
         end);

  entries_.reserve(static_cast<std::size_t>(count));
  std::size_t at = static_cast<std::size_t>(cd_offset);
  for (std::uint64_t i = 0; i < count; ++i) {
    const Cursor c(bytes, at, kCentralSize, "central directory entry");
    if (c.u32(0) != kCentralSig)
      fail("corrupt: central directory entry " + std::to_string(i + 1) + " of " +
               std::to_string(count) + " has a bad signature",
           at);
    ZipEntry e;
    e.flags = c.u16(8);
    e.method = c.u16(10);
    e.crc32 = c.u32(16);
    e.compressed_size = c.u32(20);
    e.uncompressed_size = c.u32(24);
    const std::size_t name_len = c.u16(28), extra_len = c.u16(30), comment_len = c.u16(32);
    e.local_header_offset = c.u32(42);
    const Cursor rest(bytes, at + kCentralSize, name_len + extra_len + comment_len,
                      "central directory entry's name");
    e.name = std::string(bytes.substr(at + kCentralSize, name_len));
    // ZIP64 extra field (id 1): the 64-bit values of the fields saturated at 0xffffffff.
    std::size_t x = at + kCentralSize + name_len;
    const std::size_t x_end = x + extra_len;
    while (x + 4 <= x_end) {
      const auto id = le(bytes, x, 2), len = le(bytes, x + 2, 2);
      if (x + 4 + len > x_end) break;
      if (id == 1) {
        std::size_t p = x + 4;
        auto take = [&](std::uint64_t& field) {
          if (field == 0xffffffff && p + 8 <= x + 4 + len) field = le(bytes, p, 8), p += 8;
        };
        take(e.uncompressed_size);
        take(e.compressed_size);
        take(e.local_header_offset);
      }
      x += 4 + len;
    }
    at += kCentralSize + name_len + extra_len + comment_len;
    entries_.push_back(std::move(e));
  }
  check_disjoint(bytes, entries_, cd_offset, cd_size);
}

std::string ZipReader::read(const ZipEntry& e) const {
  const auto at_local = static_cast<std::size_t>(
      std::min<std::uint64_t>(e.local_header_offset, std::numeric_limits<std::size_t>::max()));
  if (e.flags & 1)
    fail("the entry is encrypted; expected an unencrypted archive", at_local, e.name);
  if (e.method != 0 && e.method != 8)
    fail("compression method " + std::to_string(e.method) + method_name(e.method) +
             " is not supported; expected stored (0) or deflate (8)",
         at_local, e.name);
  if (e.uncompressed_size > max_entry_bytes_)
    fail("the entry inflates to " + std::to_string(e.uncompressed_size) +
             " bytes, more than the limit of " + std::to_string(max_entry_bytes_),
         at_local, e.name);
  // Deflate cannot exceed ~1032:1; a larger claim is a corrupt (or hostile) directory, refused
  // before anything is allocated for it.
  if (e.method == 8 && e.uncompressed_size > e.compressed_size * 1100 + 1024)
    fail("corrupt: " + std::to_string(e.compressed_size) + " compressed bytes cannot inflate to " +
             std::to_string(e.uncompressed_size),
         at_local, e.name);
  const std::size_t data_at = data_offset(bytes_, e);
  // Charged before inflating: the stream is cut off past the declared size, so the declared
  // size is what this entry can cost.
  if (e.uncompressed_size > budget_.bytes - inflated_)
    fail("the entry inflates to " + std::to_string(e.uncompressed_size) +
             " bytes, which with the " + std::to_string(inflated_) +
             " bytes inflated before it passes the archive's budget of " +
             std::to_string(budget_.bytes) + " inflated bytes" +
             (budget_.origin.empty() ? "" : " (" + budget_.origin + ")") +
             "; expected an export whose sensor files inflate to at most that",
         at_local, e.name);
  inflated_ += e.uncompressed_size;
  const std::string_view data = bytes_.substr(data_at, static_cast<std::size_t>(e.compressed_size));

  std::string out;
  if (e.method == 0) {
    if (e.compressed_size != e.uncompressed_size)
      fail("corrupt: a stored entry's sizes differ", at_local, e.name);
    out.assign(data);
  } else {
    out.resize(static_cast<std::size_t>(e.uncompressed_size));
    z_stream z{};
    if (inflateInit2(&z, -MAX_WBITS) != Z_OK)
      fail("zlib could not start inflating", at_local, e.name);
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    std::size_t in_left = data.size(), out_done = 0;
    int rc = Z_OK;
    // zlib counts in uInt: feed and drain in chunks so entries over 4 GiB work too.
    constexpr std::size_t kChunk = 1u << 30;
    char spare = 0;  // one byte past the declared size, to notice an entry that inflates larger
    while (rc == Z_OK) {
      const std::size_t in_now = std::min(in_left, kChunk);
      z.avail_in = static_cast<uInt>(in_now);
      if (out_done < out.size()) {
        z.next_out = reinterpret_cast<Bytef*>(out.data() + out_done);
        z.avail_out = static_cast<uInt>(std::min(out.size() - out_done, kChunk));
      } else {
        z.next_out = reinterpret_cast<Bytef*>(&spare);
        z.avail_out = 1;
      }
      const uInt out_before = z.avail_out;
      const uInt in_before = z.avail_in;
      rc = inflate(&z, Z_NO_FLUSH);
      in_left -= in_before - z.avail_in;
      if (out_done >= out.size() && z.avail_out == 0) {
        rc = Z_DATA_ERROR;
        break;
      }
      out_done += out_before - z.avail_out;
      if (rc == Z_BUF_ERROR && in_left == 0) break;
      if (rc == Z_BUF_ERROR) rc = Z_OK;
    }
    inflateEnd(&z);
    if (rc != Z_STREAM_END) {
      if (in_left == 0 && out_done < out.size() && rc != Z_DATA_ERROR)
        fail("truncated: the deflate stream ends after " + std::to_string(out_done) + " of " +
                 std::to_string(out.size()) + " bytes",
             at_local, e.name);
      fail("corrupt: the deflate stream is invalid or inflates past the declared " +
               std::to_string(out.size()) + " bytes",
           at_local, e.name);
    }
    if (out_done != out.size())
      fail("corrupt: inflated to " + std::to_string(out_done) + " bytes, the directory says " +
               std::to_string(out.size()),
           at_local, e.name);
  }
  uLong crc = crc32(0L, Z_NULL, 0);
  for (std::size_t p = 0; p < out.size(); p += 1u << 30) {
    const std::size_t n = std::min<std::size_t>(out.size() - p, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(out.data() + p), static_cast<uInt>(n));
  }
  if (static_cast<std::uint32_t>(crc) != e.crc32)
    fail("corrupt: CRC-32 mismatch (the entry's data is damaged)", at_local, e.name);
  return out;
}

}  // namespace traverse::api
