#pragma once
// The feature reader: the stored features (feature_query.hpp's query model) for the read paths,
// WFS, OGC API – Features and the exports. Every call reads one snapshot of the committed
// writes; none writes.
//
// Safe from several threads at once; errors are StoreError, QueryError for a query the schema
// does not allow, ReaderBusy when the reader has no room for it now.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "db/feature_query.hpp"
#include "db/store_error.hpp"

namespace traverse::db {

// A page read row by row at the reader's pace (a response written onto a slow socket): the count
// and the rows come from one snapshot of the store, however long the reading takes.
class FeatureCursor {
 public:
  virtual ~FeatureCursor() = default;
  // Rows matching the filter in this snapshot (ignores start_index and count).
  virtual std::int64_t matched() const = 0;
  // The next row of the page, nullptr after the last; valid until the next call.
  virtual const FeatureRow* next() = 0;
};

// Thrown by open_features when as many cursors are open as the store allows: every cursor holds
// a reader connection for as long as its client takes, so they may not take them all.
struct ReaderBusy : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Thrown when a query runs into its deadline: the backend stops it (SQLite: a progress handler)
// and nothing of it is answered. A ReaderBusy, answered 503 with Retry-After: the deadline is wall
// time, which grows with the load, so the server cannot tell a filter too costly for the data
// from a busy moment; the message says both remedies.
struct QueryTimeout : ReaderBusy {
  using ReaderBusy::ReaderBusy;
};

class FeatureReader {
 public:
  virtual ~FeatureReader() = default;
  // Rows matching the filter (ignores start_index and count).
  virtual std::int64_t count_features(const FeatureQuery& q) const = 0;
  // Visits the page in order; the visitor returns false to stop (e.g. a byte cap reached).
  // Rows are streamed from the database, never collected whole.
  virtual void read_features(const FeatureQuery& q,
                             const std::function<bool(const FeatureRow&)>& visit) const = 0;
  // The page as a cursor that holds its snapshot (and a reader connection) until destroyed;
  // throws ReaderBusy when too many are open.
  virtual std::unique_ptr<FeatureCursor> open_features(const FeatureQuery& q) const = 0;
  virtual std::optional<FeatureRow> feature(FeatureTable t, std::int64_t fid) const = 0;
  // The extent of the stored features (gpkg_contents), nullopt when the table is empty.
  virtual std::optional<std::array<double, 4>> extent(FeatureTable t) const = 0;
  // First and last value of the time column, ISO 8601 (OAPIF temporal extent).
  virtual std::optional<std::array<std::string, 2>> time_extent(FeatureTable t) const = 0;

  // Changes whenever this process commits a write: what was read before may be stale (the
  // response cache keys its answers by it). A backend shared by several servers counts the
  // others' commits too.
  virtual std::uint64_t generation() const = 0;
};

}  // namespace traverse::db
