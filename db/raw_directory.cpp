#include "db/raw_directory.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <system_error>

#include "db/random_id.hpp"

namespace traverse::db {
namespace {

// An upload being written: renamed to its SHA-256 once complete.
constexpr std::string_view kTemporaryPrefix = ".upload.tmp-";

[[noreturn]] void fail_errno(const std::string& what, const std::filesystem::path& p) {
  const std::string message = "raw store: " + what + " " + p.string() + ": " + std::strerror(errno);
  if (errno == ENOSPC || errno == EDQUOT) throw StorageFull(message);
  throw StoreError(message);
}

// A rename or a new entry is durable only once the directory itself is synced.
void fsync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail_errno("cannot open directory", dir);
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  errno = saved;
  if (rc != 0) fail_errno("cannot fsync directory", dir);
}

void write_all_synced(const std::filesystem::path& p, std::string_view bytes) {
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail_errno("cannot create", p);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int saved = errno;
      ::close(fd);
      errno = saved;
      fail_errno("cannot write", p);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    fail_errno("cannot fsync", p);
  }
  if (::close(fd) != 0) fail_errno("cannot close", p);
}

}  // namespace

RawDirectory::RawDirectory(std::filesystem::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw StoreError("raw store: cannot create " + dir_.string() + ": " + ec.message());
}

bool RawDirectory::is_sha256(std::string_view s) {
  if (s.size() != 64) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

std::filesystem::path RawDirectory::path_of(const std::string& sha256) const {
  // Also what keeps a caller's string from naming a path outside the store.
  if (!is_sha256(sha256))
    throw StoreError("raw store: '" + sha256.substr(0, 80) +
                     "' is not a SHA-256 (64 lower-case hex characters)");
  return dir_ / sha256.substr(0, 2) / sha256;
}

RawRef RawDirectory::put(std::string_view bytes) const {
  auto digest = std::async(std::launch::async, [bytes] { return sha256_hex(bytes); });
  const auto temp = dir_ / (std::string(kTemporaryPrefix) + random_hex(12));
  std::error_code ec;
  try {
    write_all_synced(temp, bytes);
  } catch (...) {
    std::filesystem::remove(temp, ec);
    digest.wait();
    throw;
  }
  RawRef ref{digest.get(), static_cast<std::int64_t>(bytes.size())};
  const auto target = path_of(ref.sha256);
  if (std::filesystem::file_size(target, ec) == bytes.size() && !ec) {
    std::filesystem::remove(temp, ec);  // the same bytes are already stored
    return ref;
  }
  const auto sub = target.parent_path();
  if (std::filesystem::create_directory(sub, ec)) fsync_directory(dir_);
  if (ec) {
    std::filesystem::remove(temp, ec);
    throw StoreError("raw store: cannot create " + sub.string() + ": " + ec.message());
  }
  try {
    std::filesystem::rename(temp, target);
  } catch (const std::filesystem::filesystem_error& e) {
    std::filesystem::remove(temp, ec);
    throw StoreError(std::string("raw store: ") + e.what());
  }
  fsync_directory(sub);
  fsync_directory(dir_);  // the temporary name is gone from here
  return ref;
}

std::string RawDirectory::read(const std::string& sha256) const {
  const auto p = path_of(sha256);
  std::ifstream in(p, std::ios::binary);
  if (!in) throw StoreError("raw store: upload " + sha256 + " is not stored (" + p.string() + ")");
  std::string bytes;
  std::error_code ec;
  const auto size = std::filesystem::file_size(p, ec);
  if (!ec) bytes.resize(size);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (static_cast<std::uintmax_t>(in.gcount()) != bytes.size())
    throw StoreError("raw store: cannot read " + p.string());
  return bytes;
}

bool RawDirectory::contains(const std::string& sha256) const {
  std::error_code ec;
  return std::filesystem::is_regular_file(path_of(sha256), ec);
}

void RawDirectory::remove(const std::string& sha256) const {
  std::error_code ec;
  if (std::filesystem::remove(path_of(sha256), ec)) fsync_directory(path_of(sha256).parent_path());
}

std::vector<std::string> RawDirectory::list() const {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& sub : std::filesystem::directory_iterator(dir_, ec)) {
    if (!sub.is_directory()) continue;
    for (const auto& f : std::filesystem::directory_iterator(sub.path(), ec)) {
      const std::string name = f.path().filename().string();
      if (f.is_regular_file() && is_sha256(name) &&
          name.compare(0, 2, sub.path().filename().string()) == 0)
        out.push_back(name);
    }
  }
  if (ec) throw StoreError("raw store: cannot list " + dir_.string() + ": " + ec.message());
  return out;
}

int RawDirectory::remove_temporaries() const {
  int n = 0;
  std::error_code ec;
  for (const auto& f : std::filesystem::directory_iterator(dir_, ec))
    if (f.path().filename().string().starts_with(kTemporaryPrefix) &&
        std::filesystem::remove(f.path(), ec))
      ++n;
  if (n > 0) fsync_directory(dir_);
  return n;
}

}  // namespace traverse::db
