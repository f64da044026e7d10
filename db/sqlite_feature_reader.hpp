#pragma once
// FeatureReader on the SQLite store's reader connections: every query becomes one parameterised
// SELECT over the feature table, with bbox going through the table's GeoPackage R-tree.
// Safe from many threads at once: each call leases its own connection from the pool.
#include <atomic>
#include <memory>

#include "db/feature_reader.hpp"
#include "db/feature_reader_common.hpp"
#include "db/feature_sql.hpp"
#include "db/read_pool.hpp"

namespace traverse::db {

class SqliteFeatureReader final : public FeatureReader {
 public:
  explicit SqliteFeatureReader(ReadPool& pool) : pool_(pool) {}

  std::int64_t count_features(const FeatureQuery& q) const override;
  void read_features(const FeatureQuery& q,
                     const std::function<bool(const FeatureRow&)>& visit) const override;
  std::unique_ptr<FeatureCursor> open_features(const FeatureQuery& q) const override;
  std::optional<FeatureRow> feature(FeatureTable t, std::int64_t fid) const override;
  std::optional<std::array<double, 4>> extent(FeatureTable t) const override;
  std::optional<std::array<std::string, 2>> time_extent(FeatureTable t) const override;
  std::uint64_t generation() const override { return sqlite::WriteTransaction::generation(); }

 private:
  ReadPool& pool_;
  // Open cursors, at most half the pool: the other half answers everything else meanwhile.
  mutable std::shared_ptr<std::atomic<int>> cursors_ = std::make_shared<std::atomic<int>>(0);
  mutable CountCache counts_;
};

}  // namespace traverse::db
