#pragma once
// What the backends' feature readers share: a query's time budget inside the database, the
// limit on open cursors, the count cache, and a feature by its fid.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "db/feature_reader.hpp"
#include "db/feature_sql_writer.hpp"

namespace traverse::db {

// What a query may still spend inside the database before its deadline. Only the time in the
// database counts, so that a page read at a slow client's pace is not cut for the client's
// slowness, while the work a filter costs is bounded however the rows are taken.
class QueryBudget {
 public:
  using Clock = std::chrono::steady_clock;
  explicit QueryBudget(const std::optional<QueryDeadline>& d)
      : deadline_(d ? *d : QueryDeadline::in(kDefaultQueryTimeoutS)),
        left_(deadline_.at - Clock::now()) {}
  // What is left for the next statement; throws QueryTimeout when nothing is.
  Clock::duration left() const {
    if (left_ <= Clock::duration::zero()) throw exceeded();
    return left_;
  }
  void spend(Clock::duration d) { left_ -= d; }
  QueryTimeout exceeded() const;

 private:
  QueryDeadline deadline_;
  Clock::duration left_;
};

// One of a reader's open cursors, counted while it lives.
class CursorSlot {
 public:
  // Throws ReaderBusy when this one would be more than half of `pool_size`: every cursor holds
  // a connection for as long as its client takes; the other half answers everything else.
  CursorSlot(std::shared_ptr<std::atomic<int>> open, int pool_size);
  CursorSlot(CursorSlot&& o) noexcept : open_(std::move(o.open_)) {}
  CursorSlot(const CursorSlot&) = delete;
  CursorSlot& operator=(const CursorSlot&) = delete;
  CursorSlot& operator=(CursorSlot&&) = delete;
  ~CursorSlot() {
    if (open_) --*open_;
  }

 private:
  std::shared_ptr<std::atomic<int>> open_;
};

// Counts are cached until the next commit: a page of a large table must not count it whole
// again for its numberMatched (WFS and OGC API clients ask for it on every page).
class CountCache {
 public:
  static std::string key(const FeatureSql& count_sql);
  std::optional<std::int64_t> find(const std::string& key, std::uint64_t generation) const;
  void put(const std::string& key, std::uint64_t generation, std::int64_t n);

 private:
  mutable std::mutex mu_;
  std::unordered_map<std::string, std::pair<std::uint64_t, std::int64_t>> counts_;
};

// The feature `fid` of table `t`, through the reader's read_features.
std::optional<FeatureRow> feature_by_fid(const FeatureReader& r, FeatureTable t, std::int64_t fid);

}  // namespace traverse::db
