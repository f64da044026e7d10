#pragma once
// Uploads byte for byte in a directory, content-addressed: DIR/<first two hex>/<sha256>. A file
// appears only complete (temp file, fsync, rename, fsync of the directory), so a crash never
// leaves a partial upload under its real name. The SQLite store keeps its raw store here; it
// knows nothing of the database that refers to the files.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "db/raw_store.hpp"

namespace traverse::db {

class RawDirectory {
 public:
  explicit RawDirectory(std::filesystem::path dir);  // creates the directory

  // Hashes and writes at once (two threads): the bytes go to a temporary file that is synced,
  // then renamed to their SHA-256 once it is known.
  RawRef put(std::string_view bytes) const;
  std::string read(const std::string& sha256) const;  // StoreError when missing
  bool contains(const std::string& sha256) const;
  void remove(const std::string& sha256) const;  // no error when already gone
  std::vector<std::string> list() const;         // the SHA-256 of every file kept
  int remove_temporaries() const;  // writes a crash cut short; only while none is running
  std::filesystem::path path_of(const std::string& sha256) const;  // StoreError if not a SHA-256

  static bool is_sha256(std::string_view s);  // 64 lower-case hex characters

 private:
  std::filesystem::path dir_;
};

}  // namespace traverse::db
