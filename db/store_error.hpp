#pragma once
// What every facet of the store throws (store.hpp): StoreError, and StorageFull when the write
// may succeed later.
#include <stdexcept>

namespace traverse::db {

struct StoreError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The disk (or the quota) is full: what was being written is not stored, and the same write
// may succeed once space is freed. Told apart so that an upload is answered "try later" and a
// job goes back to the queue rather than failing its session.
struct StorageFull : StoreError {
  using StoreError::StoreError;
};

}  // namespace traverse::db
