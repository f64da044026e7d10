#pragma once
// The raw store: uploads and push messages byte for byte, content-addressed by their SHA-256,
// so that a session can always be reconstructed again from exactly what was sent.
//
// Safe from several threads at once; errors are StoreError (StorageFull for a full disk).
#include <cstdint>
#include <string>
#include <string_view>

#include "db/sha256.hpp"
#include "db/store_error.hpp"

namespace traverse::db {

// A raw upload as kept: its SHA-256 (lower-case hex, sha256_hex) names it.
struct RawRef {
  std::string sha256;
  std::int64_t bytes = 0;
};

class RawStore {
 public:
  virtual ~RawStore() = default;

  // Returns once the bytes are durable (on disk, fsync); the same bytes twice are stored once.
  // A file is only ever seen whole: a crash leaves nothing under its name.
  virtual RawRef put_raw(std::string_view bytes) = 0;
  virtual std::string read_raw(const std::string& sha256) const = 0;  // throws if missing
  // Removes a raw file no session or push message refers to (an upload refused after put_raw).
  // The check and the removal are one step for the catalogue's writes: no session is ever left
  // referring to a missing file.
  virtual void drop_raw_if_unreferenced(const std::string& sha256) = 0;
  // At start-up, before any upload: the raw files no session or push message refers to are
  // uploads a crash cut off between put_raw and their session (never acknowledged), and
  // half-written temporaries. Removes them; returns how many raw files went.
  virtual int drop_unreferenced_raw() = 0;
};

}  // namespace traverse::db
