#pragma once
// FeatureReader on the PostgreSQL store: every query becomes one parameterised SELECT over the
// PostGIS layer (postgres/feature_sql.hpp), bbox through its GiST index, each statement within
// the query's deadline (statement_timeout). Its answers are the GeoPackage reader's. Safe from many
// threads: each call leases its own connection from the pool.
#include <atomic>
#include <memory>

#include "db/feature_reader.hpp"
#include "db/feature_reader_common.hpp"
#include "db/postgres/connection.hpp"

namespace traverse::db {

class PgFeatureReader final : public FeatureReader {
 public:
  explicit PgFeatureReader(pg::Pool& pool) : pool_(pool) {}

  std::int64_t count_features(const FeatureQuery& q) const override;
  void read_features(const FeatureQuery& q,
                     const std::function<bool(const FeatureRow&)>& visit) const override;
  std::unique_ptr<FeatureCursor> open_features(const FeatureQuery& q) const override;
  std::optional<FeatureRow> feature(FeatureTable t, std::int64_t fid) const override;
  std::optional<std::array<double, 4>> extent(FeatureTable t) const override;
  std::optional<std::array<std::string, 2>> time_extent(FeatureTable t) const override;
  // The database's generation (schema.hpp), read per call: another instance's commit counts.
  std::uint64_t generation() const override;

 private:
  pg::Pool& pool_;
  // Open cursors, at most half the pool: the other half answers everything else meanwhile.
  mutable std::shared_ptr<std::atomic<int>> cursors_ = std::make_shared<std::atomic<int>>(0);
  mutable CountCache counts_;  // until the next commit, by generation()
};

}  // namespace traverse::db
