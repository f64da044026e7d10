#include "db/feature_reader_common.hpp"

#include <algorithm>
#include <cstdio>

namespace traverse::db {

QueryTimeout QueryBudget::exceeded() const {
  char limit[32];
  std::snprintf(limit, sizeof limit, "%g", deadline_.limit_s);
  return QueryTimeout(std::string("the query took longer than ") + limit +
                      " s and was stopped; narrow the filter (a smaller box, fewer terms, "
                      "a session), or try again when the server is less busy");
}

CursorSlot::CursorSlot(std::shared_ptr<std::atomic<int>> open, int pool_size)
    : open_(std::move(open)) {
  const int count = ++*open_;
  const int allowed = std::max(1, pool_size / 2);
  if (count > allowed) {
    --*open_;
    open_.reset();
    throw ReaderBusy(std::to_string(allowed) +
                     " large pages are being written to other clients; try again in a moment");
  }
}

std::string CountCache::key(const FeatureSql& sql) {
  std::string key = sql.sql;
  for (const auto& a : sql.args) {
    key += '\x1f';
    if (const auto* i = std::get_if<std::int64_t>(&a))
      key += 'i' + std::to_string(*i);
    else if (const auto* d = std::get_if<double>(&a)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "d%.17g", *d);
      key += buf;
    } else {
      key += 's' + std::get<std::string>(a);
    }
  }
  return key;
}

std::optional<std::int64_t> CountCache::find(const std::string& key,
                                             std::uint64_t generation) const {
  std::lock_guard lock(mu_);
  const auto it = counts_.find(key);
  if (it != counts_.end() && it->second.first == generation) return it->second.second;
  return std::nullopt;
}

void CountCache::put(const std::string& key, std::uint64_t generation, std::int64_t n) {
  std::lock_guard lock(mu_);
  if (counts_.size() > 4096) counts_.clear();
  counts_[key] = {generation, n};
}

std::optional<FeatureRow> feature_by_fid(const FeatureReader& r, FeatureTable t, std::int64_t fid) {
  FeatureQuery q;
  q.table = t;
  q.filter.kind = Filter::Kind::resource_id;
  q.filter.ids = {fid};
  std::optional<FeatureRow> found;
  r.read_features(q, [&](const FeatureRow& row) {
    found = row;
    return false;
  });
  return found;
}

}  // namespace traverse::db
