// Feature queries run on the store's reader connections: each statement within the query's
// time budget, its rows read into FeatureRows (feature_sql.cpp writes the SQL).
#include "db/sqlite_feature_reader.hpp"

#include <sqlite3.h>

#include <memory>
#include <optional>

#include "db/gpkg_geometry.hpp"
#include "db/sqlite_connection.hpp"

namespace traverse::db {
namespace {

using Type = FeatureColumn::Type;

// --- running it -----------------------------------------------------------------------------

// One sqlite3_step within what is left of the query's budget: the connection's deadline is set
// to it for the step, and only the time in sqlite3_step is spent.
class Budget {
 public:
  using Clock = QueryBudget::Clock;
  explicit Budget(const std::optional<QueryDeadline>& d) : budget_(d) {}

  int step(sqlite::Connection& c, sqlite3_stmt* st) {
    const auto left = budget_.left();
    const auto start = Clock::now();
    c.set_deadline(start + left);  // cleared when the statement is done (~Prepared)
    const int rc = sqlite3_step(st);
    budget_.spend(Clock::now() - start);
    if (rc == SQLITE_INTERRUPT) throw budget_.exceeded();
    return rc;
  }

 private:
  QueryBudget budget_;
};

// A prepared statement with the query's arguments bound; sqlite::Statement has no blob reader.
// Its steps run within `budget`, which outlives it.
class Prepared {
 public:
  Prepared(sqlite::Connection& c, const FeatureSql& q, Budget* budget = nullptr)
      : conn_(c), budget_(budget) {
    if (sqlite3_prepare_v3(c.get(), q.sql.data(), static_cast<int>(q.sql.size()), 0, &st_,
                           nullptr) != SQLITE_OK)
      c.fail("preparing: " + q.sql.substr(0, 200));
    int i = 1;
    for (const auto& a : q.args) {
      int rc = SQLITE_OK;
      if (const auto* n = std::get_if<std::int64_t>(&a))
        rc = sqlite3_bind_int64(st_, i, *n);
      else if (const auto* d = std::get_if<double>(&a))
        rc = sqlite3_bind_double(st_, i, *d);
      else {
        const auto& s = std::get<std::string>(a);
        rc = sqlite3_bind_text64(st_, i, s.data(), s.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
      }
      if (rc != SQLITE_OK) c.fail("binding parameter " + std::to_string(i));
      ++i;
    }
  }
  ~Prepared() {
    sqlite3_finalize(st_);
    if (budget_) conn_.set_deadline(std::nullopt);  // the connection goes on without it
  }
  Prepared(const Prepared&) = delete;
  Prepared& operator=(const Prepared&) = delete;

  bool step() {
    const int rc = budget_ ? budget_->step(conn_, st_) : sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    conn_.fail(std::string("running: ") + std::string(sqlite3_sql(st_)).substr(0, 200));
  }
  sqlite3_stmt* get() const { return st_; }

 private:
  sqlite::Connection& conn_;
  Budget* budget_;
  sqlite3_stmt* st_ = nullptr;
};

std::string column_text(sqlite3_stmt* st, int i) {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(st, i));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(st, i))) : std::string();
}

// Fills `row` from the current result row (fid, the schema's columns, the geometry).
void read_row(sqlite3_stmt* st, const FeatureSchema& s, FeatureRow& row) {
  row.fid = sqlite3_column_int64(st, 0);
  row.values.resize(s.columns.size());
  for (std::size_t i = 0; i < s.columns.size(); ++i) {
    const int col = static_cast<int>(i) + 1;
    auto& v = row.values[i];
    if (sqlite3_column_type(st, col) == SQLITE_NULL) {
      v = std::monostate{};
      continue;
    }
    switch (s.columns[i].type) {
      case Type::integer:
      case Type::boolean:
        v = static_cast<std::int64_t>(sqlite3_column_int64(st, col));
        break;
      case Type::real:
        v = sqlite3_column_double(st, col);
        break;
      case Type::text:
      case Type::datetime:
        v = column_text(st, col);
        break;
    }
  }
  const int g = static_cast<int>(s.columns.size()) + 1;
  row.coordinates.clear();
  if (sqlite3_column_type(st, g) == SQLITE_NULL) return;
  const auto* blob = static_cast<const char*>(sqlite3_column_blob(st, g));
  const auto bytes = static_cast<std::size_t>(sqlite3_column_bytes(st, g));
  auto coords = gpkg_coordinates(std::string_view(blob ? blob : "", blob ? bytes : 0));
  if (!coords)
    throw StoreError(std::string(to_string(s.table)) + " fid " + std::to_string(row.fid) +
                     ": the geometry is not a readable GeoPackage blob");
  row.coordinates = std::move(*coords);
}

}  // namespace

std::int64_t SqliteFeatureReader::count_features(const FeatureQuery& q) const {
  const auto sql = feature_count_sql(q);
  const std::string key = CountCache::key(sql);
  // Read the generation before counting: a commit during the count makes the entry stale.
  const std::uint64_t generation = sqlite::WriteTransaction::generation();
  if (const auto n = counts_.find(key, generation)) return *n;
  Budget budget(q.deadline);
  auto c = pool_.acquire();
  Prepared st(*c, sql, &budget);
  st.step();
  const std::int64_t n = sqlite3_column_int64(st.get(), 0);
  counts_.put(key, generation, n);
  return n;
}

void SqliteFeatureReader::read_features(const FeatureQuery& q,
                                        const std::function<bool(const FeatureRow&)>& visit) const {
  const auto sql = feature_select_sql(q);
  const auto& schema = feature_schema(q.table);
  Budget budget(q.deadline);
  auto c = pool_.acquire();
  Prepared st(*c, sql, &budget);
  FeatureRow row;  // reused: its strings and vectors keep their capacity from row to row
  while (st.step()) {
    read_row(st.get(), schema, row);
    if (!visit(row)) break;
  }
}

namespace {

// Holds a read transaction on its leased connection, so that its count and its rows agree
// whatever commits meanwhile (WAL readers keep their snapshot).
class SqliteFeatureCursor final : public FeatureCursor {
 public:
  SqliteFeatureCursor(CursorSlot slot, ReadPool::Lease lease, const FeatureSchema& schema,
                      const FeatureSql& select, const FeatureSql& count_sql,
                      const std::optional<QueryDeadline>& deadline)
      : slot_(std::move(slot)), lease_(std::move(lease)), schema_(schema), budget_(deadline) {
    lease_->exec("BEGIN");
    try {
      {
        Prepared count(*lease_, count_sql, &budget_);  // the first read fixes the snapshot
        count.step();
        matched_ = sqlite3_column_int64(count.get(), 0);
      }
      select_.emplace(*lease_, select, &budget_);
    } catch (...) {
      end();
      throw;
    }
  }
  ~SqliteFeatureCursor() override {
    select_.reset();
    end();
  }
  std::int64_t matched() const override { return matched_; }
  const FeatureRow* next() override {
    if (!select_ || !select_->step()) {
      select_.reset();  // done: the statement goes, the snapshot stays until the cursor does
      return nullptr;
    }
    read_row(select_->get(), schema_, row_);
    return &row_;
  }

 private:
  void end() noexcept {
    try {
      lease_->exec("COMMIT");
    } catch (...) {  // a read transaction has nothing to lose; the connection stays usable
    }
  }
  CursorSlot slot_;
  ReadPool::Lease lease_;
  const FeatureSchema& schema_;
  Budget budget_;  // the count's and the rows' together; declared before the statement
  std::optional<Prepared> select_;
  std::int64_t matched_ = 0;
  FeatureRow row_;
};

}  // namespace

std::unique_ptr<FeatureCursor> SqliteFeatureReader::open_features(const FeatureQuery& q) const {
  // A bad query is refused before a connection is taken.
  const FeatureSql select = feature_select_sql(q), count = feature_count_sql(q);
  CursorSlot slot(cursors_, pool_.max_size());
  return std::make_unique<SqliteFeatureCursor>(std::move(slot), pool_.acquire(),
                                               feature_schema(q.table), select, count, q.deadline);
}

std::optional<FeatureRow> SqliteFeatureReader::feature(FeatureTable t, std::int64_t fid) const {
  return feature_by_fid(*this, t, fid);
}

std::optional<std::array<double, 4>> SqliteFeatureReader::extent(FeatureTable t) const {
  const std::string table(to_string(t));
  auto c = pool_.acquire();
  {
    Prepared any(*c, {"SELECT EXISTS (SELECT 1 FROM " + quoted_name(table) + ")", {}});
    if (!any.step() || sqlite3_column_int64(any.get(), 0) == 0) return std::nullopt;
  }
  auto read4 = [](Prepared& st) -> std::optional<std::array<double, 4>> {
    if (!st.step()) return std::nullopt;
    std::array<double, 4> e{};
    for (int i = 0; i < 4; ++i) {
      if (sqlite3_column_type(st.get(), i) == SQLITE_NULL) return std::nullopt;
      e[static_cast<std::size_t>(i)] = sqlite3_column_double(st.get(), i);
    }
    return e;
  };
  {
    Prepared st(
        *c, {"SELECT min_x, min_y, max_x, max_y FROM gpkg_contents WHERE table_name = ?", {table}});
    if (auto e = read4(st)) return e;
  }
  // gpkg_contents without an extent: the R-tree has it (NULL when no row has a geometry).
  Prepared st(*c, {"SELECT min(minx), min(miny), max(maxx), max(maxy) FROM " +
                       quoted_name("rtree_" + table + "_geom"),
                   {}});
  return read4(st);
}

std::optional<std::array<std::string, 2>> SqliteFeatureReader::time_extent(FeatureTable t) const {
  const auto& s = feature_schema(t);
  if (s.time_column.empty()) return std::nullopt;
  const auto c_name = quoted_name(s.time_column);
  auto c = pool_.acquire();
  // Two subqueries, each a single min() or max(): SQLite then reads one end of the time index
  // instead of scanning the table (as it does for min() and max() in one SELECT).
  const std::string table = quoted_name(to_string(t));
  Prepared st(*c, {"SELECT (SELECT min(" + c_name + ") FROM " + table + "), (SELECT max(" + c_name +
                       ") FROM " + table + ")",
                   {}});
  if (!st.step() || sqlite3_column_type(st.get(), 0) == SQLITE_NULL) return std::nullopt;
  return std::array<std::string, 2>{column_text(st.get(), 0), column_text(st.get(), 1)};
}

}  // namespace traverse::db
