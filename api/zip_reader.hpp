#pragma once
// Reads a zip archive held in memory (Sensor Logger's export) with libzip, which finds the
// central directory (ZIP64 included), locates each entry's data past its local header (data
// descriptors included), inflates it and checks its CRC-32. Stored and deflated entries are
// read; encryption, multi-disk archives and other compression methods are refused with a
// ParseError saying so.
//
// The cost of an archive is bounded before anything is inflated, which libzip leaves to its
// caller: entries whose headers and data cannot all fit before the central directory share bytes
// (with each other or with the directory) and are refused when the archive is opened, since one
// deflate stream named by many entries would be inflated once per entry; and every read()
// counts the entry's declared size against the archive's budget of inflated bytes, refusing it
// before inflating when the budget would be passed, and stops an entry that inflates past it.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "api/parse_error.hpp"

struct zip;  // libzip's zip_t

namespace traverse::api {

struct ZipEntry {
  std::string name;          // as stored, '/'-separated; directories end with '/'
  std::uint16_t method = 0;  // 0 stored, 8 deflate
  bool encrypted = false;
  std::uint32_t crc32 = 0;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
  std::uint64_t index = 0;  // its place in the central directory
  bool is_directory() const { return !name.empty() && name.back() == '/'; }
};

// How many bytes all the entries read from one archive may inflate to, together.
struct InflateBudget {
  std::uint64_t bytes = std::numeric_limits<std::uint64_t>::max();  // the default: no budget
  std::string origin;  // what sets it, named in the error ("4 × --max-upload-mb")
};

class ZipReader {
 public:
  // Reads the central directory and every entry's local header; `bytes` must outlive the
  // reader. Throws ParseError for anything that is not a readable zip archive (truncated,
  // corrupt, multi-disk) and for entries that share or overlap their bytes.
  static constexpr std::uint64_t kMaxEntryBytes = std::uint64_t{2} << 30;
  explicit ZipReader(std::string_view bytes, std::uint64_t max_entry_bytes = kMaxEntryBytes,
                     InflateBudget budget = {});
  ~ZipReader();
  ZipReader(ZipReader&&) noexcept;
  ZipReader& operator=(ZipReader&&) noexcept;

  const std::vector<ZipEntry>& entries() const { return entries_; }

  // The entry's contents, inflated and CRC-checked. Throws ParseError naming the entry. Its
  // declared size is charged to the budget first (the entry is cut off past that size), so
  // one reader must not be shared between threads.
  std::string read(const ZipEntry& entry) const;

  // Bytes charged to the budget so far.
  std::uint64_t inflated() const { return inflated_; }

 private:
  struct Discard {
    void operator()(zip* archive) const;
  };
  std::unique_ptr<zip, Discard> archive_;
  std::uint64_t max_entry_bytes_;
  InflateBudget budget_;
  mutable std::uint64_t inflated_ = 0;
  std::vector<ZipEntry> entries_;
};

// True when the bytes open like a zip archive ("PK\3\4", or "PK\5\6" for an empty one).
bool looks_like_zip(std::string_view bytes);

}  // namespace traverse::api
