// PLACEHOLDER until the PostGIS feature reader lands: every query throws.
#include "db/postgres/feature_reader.hpp"

#include "db/postgres/schema.hpp"

namespace traverse::db {
namespace {
[[noreturn]] void not_yet() {
  throw StoreError("the PostGIS feature reader is not built yet");
}
}  // namespace

std::int64_t PgFeatureReader::count_features(const FeatureQuery&) const {
  not_yet();
}
void PgFeatureReader::read_features(const FeatureQuery&,
                                    const std::function<bool(const FeatureRow&)>&) const {
  not_yet();
}
std::unique_ptr<FeatureCursor> PgFeatureReader::open_features(const FeatureQuery&) const {
  not_yet();
}
std::optional<FeatureRow> PgFeatureReader::feature(FeatureTable, std::int64_t) const {
  not_yet();
}
std::optional<std::array<double, 4>> PgFeatureReader::extent(FeatureTable) const {
  not_yet();
}
std::optional<std::array<std::string, 2>> PgFeatureReader::time_extent(FeatureTable) const {
  not_yet();
}
std::uint64_t PgFeatureReader::generation() const {
  auto c = pool_.acquire();
  return pg::read_generation(*c);
}

}  // namespace traverse::db
