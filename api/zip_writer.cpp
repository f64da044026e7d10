// Why libzip: the reader uses it, so the writer does too, and ZIP64, the CRC and the directory
// are written by code that many others read back. The archive is built in a libzip buffer
// source, then copied out of it once libzip has closed it.
#include "api/zip_writer.hpp"

#include <zip.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace traverse::api {
namespace {

// 1980-01-01 00:00 in MS-DOS form: entries carry no meaningful modification time.
constexpr zip_uint16_t kDosTime = 0, kDosDate = (0 << 9) | (1 << 5) | 1;
constexpr zip_uint32_t kRegularFile = 0100644u << 16;  // Unix mode in the high half: rw-r--r--
// zlib's default level, as this writer always used (libzip's own default is 9).
constexpr zip_uint32_t kDeflateLevel = 6;

[[noreturn]] void fail(const std::string& what, zip_error_t* error) {
  throw std::runtime_error("zip archive: " + what + ": " + zip_error_strerror(error));
}

struct Error {
  zip_error_t e;
  Error() { zip_error_init(&e); }
  ~Error() { zip_error_fini(&e); }
};

struct FreeSource {
  void operator()(zip_source_t* s) const { zip_source_free(s); }
};
using Source = std::unique_ptr<zip_source_t, FreeSource>;

}  // namespace

void ZipWriter::add(std::string_view name, std::string_view data, Method method) {
  if (name.size() > 0xffff)
    throw std::length_error("zip entry \"" + std::string(name.substr(0, 64)) +
                            "…\": the name is longer than 65535 bytes");
  if (std::any_of(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.name == name; }))
    throw std::invalid_argument("zip entry \"" + std::string(name) + "\": added twice");
  entries_.push_back({std::string(name), std::string(data), method});
}

std::string ZipWriter::finish() const {
  // libzip writes nothing for an archive without entries: the end record alone is one.
  if (entries_.empty()) return std::string("PK\x05\x06", 4) + std::string(18, '\0');
  Error error;
  const Source out(zip_source_buffer_create(nullptr, 0, 0, &error.e));
  if (!out) fail("no buffer for it", &error.e);
  zip_t* archive = zip_open_from_source(out.get(), ZIP_TRUNCATE, &error.e);
  if (archive == nullptr) fail("could not start it", &error.e);
  zip_source_keep(out.get());  // the archive frees its reference when closed; this one stays
  const auto give_up = [&](const std::string& what) {
    std::string why = zip_strerror(archive);
    zip_discard(archive);
    throw std::runtime_error("zip archive: " + what + ": " + why);
  };
  for (const Entry& e : entries_) {
    zip_source_t* data = zip_source_buffer(archive, e.data.data(), e.data.size(), 0);
    if (data == nullptr) give_up("no buffer for \"" + e.name + "\"");
    const zip_int64_t at = zip_file_add(archive, e.name.c_str(), data, ZIP_FL_ENC_UTF_8);
    if (at < 0) {
      zip_source_free(data);  // still ours when it was not added
      give_up("could not add \"" + e.name + "\"");
    }
    const auto i = static_cast<zip_uint64_t>(at);
    if (zip_set_file_compression(archive, i,
                                 e.method == Method::deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE,
                                 kDeflateLevel) != 0 ||
        zip_file_set_dostime(archive, i, kDosTime, kDosDate, 0) != 0 ||
        zip_file_set_external_attributes(archive, i, 0, ZIP_OPSYS_UNIX, kRegularFile) != 0)
      give_up("could not describe \"" + e.name + "\"");
  }
  if (zip_close(archive) != 0) give_up("could not be written");

  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_source_stat(out.get(), &st) != 0 || (st.valid & ZIP_STAT_SIZE) == 0)
    fail("its size is unknown", zip_source_error(out.get()));
  if (zip_source_open(out.get()) != 0) fail("could not be read back", zip_source_error(out.get()));
  std::string bytes(static_cast<std::size_t>(st.size), '\0');
  std::size_t done = 0;
  while (done < bytes.size()) {
    const zip_int64_t n = zip_source_read(out.get(), bytes.data() + done, bytes.size() - done);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  zip_source_close(out.get());
  if (done != bytes.size()) fail("could not be read back", zip_source_error(out.get()));
  return bytes;
}

}  // namespace traverse::api
