// Why libzip: the zip format has corners (ZIP64 records, data descriptors, names in two
// encodings, the CRC checked at the end of a read) that a library kept by others and used by
// many gets right; this file keeps what libzip leaves to its caller when the archive comes from
// the internet: what reading it may cost, checked from the central directory before anything is
// inflated, the two methods Sensor Logger writes, and messages that name the entry and what is
// wrong with it. libzip's ZIP_CHECKCONS is not asked for: libzip 1.7 then also refuses what
// common writers produce (macOS's Archive Utility gives the compressed size in a local header
// whose data descriptor carries it too), and the bound it adds, data before the directory, is
// checked here.
#include "api/zip_reader.hpp"

#include <zip.h>

#include <algorithm>
#include <new>

namespace traverse::api {
namespace {

// Fixed sizes of the records around the entries (PKWARE APPNOTE 4.3).
constexpr std::uint64_t kEndSize = 22, kCentralSize = 46, kLocalSize = 30;

[[noreturn]] void fail(std::string detail, const std::string& entry = {}) {
  ParseLocation where;
  if (!entry.empty()) where.field = "zip entry \"" + entry + "\"";
  throw ParseError(std::move(where), "zip archive: " + std::move(detail));
}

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

std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
  return b > UINT64_MAX - a ? UINT64_MAX : a + b;
}

// What libzip's error says, in the words of the other messages: `part` is what was being read
// ("the entry's data"), named when it runs past the end of the input. Throws for memory.
std::string problem(zip_error_t* error, const std::string& part) {
  switch (zip_error_code_zip(error)) {
    case ZIP_ER_MEMORY:
      throw std::bad_alloc();
    case ZIP_ER_CRC:
      return "corrupt: CRC-32 mismatch (the entry's data is damaged)";
    case ZIP_ER_ZLIB:
    case ZIP_ER_COMPRESSED_DATA:
      return "corrupt: the deflate stream is invalid";
    case ZIP_ER_EOF:
    case ZIP_ER_SEEK:
    case ZIP_ER_READ:
    case ZIP_ER_INVAL:  // a seek or a window past the end of the buffer
      return "truncated: " + part + " runs past the end of the input";
    default:
      return std::string("corrupt: ") + part + ": libzip says \"" + zip_error_strerror(error) +
             "\"";
  }
}

// The bytes of an entry's extra fields in its local header or central directory entry, as
// libzip keeps them (without the ZIP64 field, which it reads itself).
std::uint64_t extra_bytes(zip_t* archive, zip_uint64_t i, zip_flags_t where,
                          const std::string& name) {
  const zip_int16_t count = zip_file_extra_fields_count(archive, i, where);
  if (count < 0)
    fail(problem(zip_get_error(archive),
                 where == ZIP_FL_LOCAL ? "the entry's local header" : "the central directory"),
         name);
  std::uint64_t bytes = 0;
  for (zip_uint16_t k = 0; k < static_cast<zip_uint16_t>(count); ++k) {
    zip_uint16_t id = 0, length = 0;
    zip_file_extra_field_get(archive, i, k, &id, &length, where);
    bytes += 4 + length;
  }
  return bytes;
}

// The archive over `bytes` (which it does not copy), or a ParseError saying why there is none.
zip_t* open_archive(std::string_view bytes) {
  if (bytes.size() < kEndSize)
    fail("truncated: " + std::to_string(bytes.size()) +
         " bytes cannot hold the end-of-central-directory record (22 bytes)");
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* source = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
  zip_t* opened = source ? zip_open_from_source(source, ZIP_RDONLY, &error) : nullptr;
  if (opened == nullptr) {
    if (source) zip_source_free(source);  // the archive owns it once opened
    const int code = zip_error_code_zip(&error);
    const std::string libzip_says = zip_error_strerror(&error);
    zip_error_fini(&error);
    if (code == ZIP_ER_MEMORY) throw std::bad_alloc();
    // libzip looks for the end record over the longest comment (65535 bytes) back from the end.
    if (code == ZIP_ER_NOZIP)
      fail("truncated or corrupt: no end-of-central-directory record in the last " +
           std::to_string(std::min<std::size_t>(bytes.size(), kEndSize + 0xffff)) +
           " bytes (the archive was cut short?)");
    if (code == ZIP_ER_MULTIDISK) fail("multi-disk (split) archives are not supported");
    if (code == ZIP_ER_INCONS)
      fail("corrupt: the central directory is inconsistent (with its end record or itself)");
    fail("corrupt: libzip says \"" + libzip_says + "\"");
  }
  zip_error_fini(&error);
  return opened;
}

// The central directory's entries, into `entries`; the directory's size in bytes, its end
// record included.
std::uint64_t read_directory(zip_t* archive, std::vector<ZipEntry>& entries) {
  const zip_int64_t count = zip_get_num_entries(archive, 0);
  entries.reserve(static_cast<std::size_t>(count));
  int comment_bytes = 0;
  zip_get_archive_comment(archive, &comment_bytes, ZIP_FL_ENC_RAW);
  std::uint64_t directory = kEndSize + static_cast<std::uint64_t>(comment_bytes);
  for (zip_int64_t i = 0; i < count; ++i) {
    const auto at = static_cast<zip_uint64_t>(i);
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat_index(archive, at, ZIP_FL_ENC_RAW, &st) != 0)
      fail(problem(zip_get_error(archive), "central directory entry " + std::to_string(i + 1) +
                                               " of " + std::to_string(count)));
    constexpr zip_uint64_t kNeed = ZIP_STAT_NAME | ZIP_STAT_SIZE | ZIP_STAT_COMP_SIZE |
                                   ZIP_STAT_CRC | ZIP_STAT_COMP_METHOD | ZIP_STAT_ENCRYPTION_METHOD;
    if ((st.valid & kNeed) != kNeed)
      fail("central directory entry " + std::to_string(i + 1) + " of " + std::to_string(count) +
           " is incomplete");
    ZipEntry e;
    e.name = st.name;
    e.method = st.comp_method;
    e.encrypted = st.encryption_method != ZIP_EM_NONE;
    e.crc32 = st.crc;
    e.compressed_size = st.comp_size;
    e.uncompressed_size = st.size;
    e.index = at;
    zip_uint32_t comment = 0;
    zip_file_get_comment(archive, at, &comment, ZIP_FL_ENC_RAW);
    directory +=
        kCentralSize + e.name.size() + extra_bytes(archive, at, ZIP_FL_CENTRAL, e.name) + comment;
    entries.push_back(std::move(e));
  }
  return directory;
}

// Each entry's bytes (local header through compressed data) must be its own: entries sharing
// a deflate stream cost one inflation each for a single copy of the bytes (a 258 kB archive
// of 1,000 entries naming one 200 MB stream took 13 minutes of CPU), and data inside the
// central directory is not data. libzip gives no entry's offset, so the test is by size:
// headers and data that are apart from each other and from the directory fit in the bytes
// before it, and whatever fits there inflates to at most ~1100 times the input.
void check_entries_apart(zip_t* archive, const std::vector<ZipEntry>& entries,
                         std::uint64_t archive_bytes, std::uint64_t directory) {
  const std::uint64_t room = archive_bytes > directory ? archive_bytes - directory : 0;
  std::uint64_t used = 0;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const ZipEntry& e = entries[k];
    const std::uint64_t span = saturating_add(
        kLocalSize + e.name.size() + extra_bytes(archive, e.index, ZIP_FL_LOCAL, e.name),
        e.compressed_size);
    const std::uint64_t total = saturating_add(used, span);
    if (total <= room) {
      used = total;
      continue;
    }
    const std::string what = " take at least " + std::to_string(total) + " bytes, more than the " +
                             std::to_string(room) +
                             " bytes the archive holds before its central directory";
    if (k == 0)
      fail("the entry's local header and data" + what +
               ": they overlap the central directory or run past the end of the input; expected "
               "them apart from it",
           e.name);
    fail("the local headers and data of the " + std::to_string(k + 1) + " entries up to this one" +
             what +
             ": entries share bytes (with each other or with the directory); expected every "
             "entry to have a header and data of its own",
         e.name);
  }
}

}  // namespace

bool looks_like_zip(std::string_view bytes) {
  return bytes.starts_with("PK\x03\x04") || bytes.starts_with("PK\x05\x06");
}

void ZipReader::Discard::operator()(zip* archive) const {
  zip_discard(archive);
}

ZipReader::~ZipReader() = default;
ZipReader::ZipReader(ZipReader&&) noexcept = default;
ZipReader& ZipReader::operator=(ZipReader&&) noexcept = default;

ZipReader::ZipReader(std::string_view bytes, std::uint64_t max_entry_bytes, InflateBudget budget)
    : max_entry_bytes_(max_entry_bytes), budget_(std::move(budget)) {
  archive_.reset(open_archive(bytes));
  const std::uint64_t directory = read_directory(archive_.get(), entries_);
  check_entries_apart(archive_.get(), entries_, bytes.size(), directory);
}

std::string ZipReader::read(const ZipEntry& e) const {
  if (e.encrypted) fail("the entry is encrypted; expected an unencrypted archive", e.name);
  if (e.method != ZIP_CM_STORE && e.method != ZIP_CM_DEFLATE)
    fail("compression method " + std::to_string(e.method) + method_name(e.method) +
             " is not supported; expected stored (0) or deflate (8)",
         e.name);
  if (e.uncompressed_size > max_entry_bytes_)
    fail("the entry inflates to " + std::to_string(e.uncompressed_size) +
             " bytes, more than the limit of " + std::to_string(max_entry_bytes_),
         e.name);
  // Deflate cannot exceed ~1032:1; a larger claim is a corrupt (or hostile) directory, refused
  // before anything is allocated for it.
  if (e.method == ZIP_CM_DEFLATE && e.uncompressed_size > 1024 &&
      (e.uncompressed_size - 1024) / 1100 > e.compressed_size)
    fail("corrupt: " + std::to_string(e.compressed_size) + " compressed bytes cannot inflate to " +
             std::to_string(e.uncompressed_size),
         e.name);
  // Charged before inflating: the read stops past the declared size, so the declared size is
  // what this entry can cost.
  if (e.uncompressed_size > budget_.bytes - inflated_)
    fail("the entry inflates to " + std::to_string(e.uncompressed_size) +
             " bytes, which with the " + std::to_string(inflated_) +
             " bytes inflated before it passes the archive's budget of " +
             std::to_string(budget_.bytes) + " inflated bytes" +
             (budget_.origin.empty() ? "" : " (" + budget_.origin + ")") +
             "; expected an export whose sensor files inflate to at most that",
         e.name);
  inflated_ += e.uncompressed_size;
  if (e.method == ZIP_CM_STORE && e.compressed_size != e.uncompressed_size)
    fail("corrupt: a stored entry's sizes differ", e.name);

  const std::unique_ptr<zip_file_t, int (*)(zip_file_t*)> file(
      zip_fopen_index(archive_.get(), e.index, 0), zip_fclose);
  const std::string data = "the entry's data";
  if (!file) fail(problem(zip_get_error(archive_.get()), data), e.name);
  std::string out(static_cast<std::size_t>(e.uncompressed_size), '\0');
  std::size_t done = 0;
  while (done < out.size()) {
    const zip_int64_t n = zip_fread(file.get(), out.data() + done, out.size() - done);
    if (n == 0) break;
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    // libzip checks the CRC and the size where the data ends: here, before the declared size.
    const int code = zip_error_code_zip(zip_file_get_error(file.get()));
    if (code != ZIP_ER_CRC && code != ZIP_ER_INCONS)
      fail(problem(zip_file_get_error(file.get()), data), e.name);
    break;
  }
  if (done < out.size())
    fail(std::string("truncated: the ") +
             (e.method == ZIP_CM_DEFLATE ? "deflate stream" : "entry's data") + " ends after " +
             std::to_string(done) + " of " + std::to_string(out.size()) + " bytes",
         e.name);
  // One byte more: an entry inflating past its declared size is cut off there, and reaching
  // the end is where libzip compares the CRC-32.
  char spare = 0;
  const zip_int64_t more = zip_fread(file.get(), &spare, 1);
  if (more > 0)
    fail("corrupt: the deflate stream inflates past the declared " + std::to_string(out.size()) +
             " bytes",
         e.name);
  if (more < 0) fail(problem(zip_file_get_error(file.get()), data), e.name);
  return out;
}

}  // namespace traverse::api
