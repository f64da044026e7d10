// Feature queries on the PostgreSQL store: each runs inside a read-only transaction on a leased
// connection, every statement with `SET LOCAL statement_timeout` at what is left of its budget,
// its rows fetched from a cursor in batches (streamed, never the whole result at once) and
// read into FeatureRows (postgres/feature_sql.cpp writes the SQL).
#include "db/postgres/feature_reader.hpp"

#include <cmath>

#include "db/feature_reader_common.hpp"
#include "db/gpkg_geometry.hpp"
#include "db/postgres/feature_sql.hpp"
#include "db/postgres/schema.hpp"

namespace traverse::db {
namespace {

using Type = FeatureColumn::Type;
using Clock = QueryBudget::Clock;

// A cursor's FETCH size: a page of steps in one round trip; trajectories are long lines.
int batch_rows(FeatureTable t) {
  return t == FeatureTable::trajectories ? 20 : 1000;
}

pg::Params params_of(const FeatureSql& q) {
  pg::Params p;
  for (const auto& a : q.args) std::visit([&](const auto& v) { p.add(v); }, a);
  return p;
}

// One statement within what is left of `budget`: statement_timeout set for the caller's
// transaction only (set_config's is_local), whole milliseconds, at least one (0 would mean
// none). A statement the server cancelled for it (SQLSTATE 57014) is a QueryTimeout. With it:
// no JIT, which compiles for the estimated cost of a large scan (90 ms measured on a bbox page
// of 10 million steps) what runs in milliseconds; and a cursor's plan for all of its rows, not
// for the first tenth (cursor_tuple_fraction), since the page is read whole.
pg::Result timed(pg::Connection& c, QueryBudget& budget, std::string_view sql,
                 const pg::Params& params = {}) {
  const auto left = std::chrono::duration<double, std::milli>(budget.left()).count();
  c.exec(
      "SELECT set_config('statement_timeout', $1, true), set_config('jit', 'off', true), "
      "set_config('cursor_tuple_fraction', '1', true)",
      pg::Params().add(
          std::to_string(std::max<long long>(1, static_cast<long long>(std::ceil(left))))));
  const auto start = Clock::now();
  try {
    auto r = c.exec(sql, params);
    budget.spend(Clock::now() - start);
    return r;
  } catch (const pg::Error& e) {
    budget.spend(Clock::now() - start);
    if (e.sqlstate == "57014") throw budget.exceeded();
    throw;
  }
}

// Hex digits of a bytea in text form ("\x…") as its bytes, into `out` (reused row to row).
bool unhex(std::string_view hex, std::string& out) {
  auto digit = [](char c) {
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
  };
  if (hex.size() < 2 || hex[0] != '\\' || hex[1] != 'x' || hex.size() % 2) return false;
  out.resize((hex.size() - 2) / 2);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const int hi = digit(hex[2 + 2 * i]), lo = digit(hex[3 + 2 * i]);
    if (hi < 0 || lo < 0) return false;
    out[i] = static_cast<char>(hi * 16 + lo);
  }
  return true;
}

// Fills `row` from result row `i` (fid, the schema's columns, the geometry as WKB).
void read_row(const pg::Result& r, int i, const FeatureSchema& s, FeatureRow& row,
              std::string& wkb) {
  row.fid = r.integer(i, 0);
  row.values.resize(s.columns.size());
  for (std::size_t k = 0; k < s.columns.size(); ++k) {
    const int col = static_cast<int>(k) + 1;
    auto& v = row.values[k];
    if (r.is_null(i, col)) {
      v = std::monostate{};
      continue;
    }
    switch (s.columns[k].type) {
      case Type::integer:
      case Type::boolean:
        v = r.integer(i, col);
        break;
      case Type::real:
        v = r.real(i, col);
        break;
      case Type::text:
      case Type::datetime:
        v = r.text(i, col);
        break;
    }
  }
  const int g = static_cast<int>(s.columns.size()) + 1;
  row.coordinates.clear();
  if (r.is_null(i, g)) return;
  std::optional<std::vector<std::array<double, 3>>> coords;
  if (unhex(r.view(i, g), wkb)) coords = wkb_coordinates(wkb);
  if (!coords)
    throw StoreError(std::string(to_string(s.table)) + " fid " + std::to_string(row.fid) +
                     ": the geometry is not readable WKB");
  row.coordinates = std::move(*coords);
}

// A page's rows from a cursor declared in the caller's transaction, fetched in batches within
// the budget: only the FETCHes count against it, not the time the reader takes between them.
class Rows {
 public:
  Rows(pg::Connection& c, QueryBudget& budget, const FeatureQuery& q, const FeatureSql& select)
      : c_(c),
        budget_(budget),
        schema_(feature_schema(q.table)),
        left_(q.count),
        fetch_("FETCH " + std::to_string(batch_rows(q.table)) + " FROM traverse_page") {
    timed(c_, budget_, "DECLARE traverse_page NO SCROLL CURSOR FOR " + select.sql,
          params_of(select));
  }
  const FeatureRow* next() {
    if (at_ == rows_) {
      if (done_) return nullptr;
      batch_ = timed(c_, budget_, fetch_);
      rows_ = batch_->rows(), at_ = 0;
      done_ = rows_ < batch_rows(schema_.table) || (left_ >= 0 && (left_ -= rows_) <= 0);
      if (rows_ == 0) return nullptr;
    }
    read_row(*batch_, at_++, schema_, row_, wkb_);
    return &row_;
  }

 private:
  pg::Connection& c_;
  QueryBudget& budget_;
  const FeatureSchema& schema_;
  std::int64_t left_;  // rows the page may still have, -1 for all
  std::string fetch_;
  std::optional<pg::Result> batch_;
  int rows_ = 0, at_ = 0;
  bool done_ = false;
  FeatureRow row_;  // reused: its strings and vectors keep their capacity from row to row
  std::string wkb_;
};

constexpr std::string_view kReadOnly = "BEGIN READ ONLY";
// The count and the rows of a cursor from one snapshot.
constexpr std::string_view kSnapshot = "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY";

// Holds its transaction (and so its snapshot and its connection) until destroyed.
class PgFeatureCursor final : public FeatureCursor {
 public:
  PgFeatureCursor(CursorSlot slot, pg::Pool::Lease lease, const FeatureQuery& q,
                  const FeatureSql& select, const FeatureSql& count)
      : slot_(std::move(slot)),
        lease_(std::move(lease)),
        tx_(*lease_, kSnapshot),
        budget_(q.deadline) {
    matched_ = timed(*lease_, budget_, count.sql, params_of(count)).integer(0, 0);
    rows_.emplace(*lease_, budget_, q, select);
  }
  std::int64_t matched() const override { return matched_; }
  const FeatureRow* next() override { return rows_->next(); }

 private:
  CursorSlot slot_;
  pg::Pool::Lease lease_;
  pg::Transaction tx_;  // rolled back at the end: it wrote nothing
  QueryBudget budget_;  // the count's and the rows' together
  std::optional<Rows> rows_;
  std::int64_t matched_ = 0;
};

}  // namespace

std::int64_t PgFeatureReader::count_features(const FeatureQuery& q) const {
  const auto sql = pg::feature_count_sql(q);
  const std::string key = CountCache::key(sql);
  // Read the generation before counting: a commit during the count makes the entry stale.
  const std::uint64_t gen = generation();
  if (const auto n = counts_.find(key, gen)) return *n;
  QueryBudget budget(q.deadline);
  auto c = pool_.acquire();
  pg::Transaction tx(*c, kReadOnly);
  const std::int64_t n = timed(*c, budget, sql.sql, params_of(sql)).integer(0, 0);
  counts_.put(key, gen, n);
  return n;
}

void PgFeatureReader::read_features(const FeatureQuery& q,
                                    const std::function<bool(const FeatureRow&)>& visit) const {
  const auto sql = pg::feature_select_sql(q);
  QueryBudget budget(q.deadline);
  auto c = pool_.acquire();
  pg::Transaction tx(*c, kReadOnly);
  Rows rows(*c, budget, q, sql);
  while (const FeatureRow* row = rows.next())
    if (!visit(*row)) break;
}

std::unique_ptr<FeatureCursor> PgFeatureReader::open_features(const FeatureQuery& q) const {
  // A bad query is refused before a connection is taken.
  const FeatureSql select = pg::feature_select_sql(q), count = pg::feature_count_sql(q);
  CursorSlot slot(cursors_, pool_.max_size());
  return std::make_unique<PgFeatureCursor>(std::move(slot), pool_.acquire(), q, select, count);
}

std::optional<FeatureRow> PgFeatureReader::feature(FeatureTable t, std::int64_t fid) const {
  return feature_by_fid(*this, t, fid);
}

std::optional<std::array<double, 4>> PgFeatureReader::extent(FeatureTable t) const {
  auto c = pool_.acquire();
  // The sessions' extents together: exact after a delete, without reading the layer.
  const auto r = c->exec(
      "SELECT min(min_x), min(min_y), max(max_x), max(max_y) FROM session_extents "
      "WHERE table_name = $1",
      pg::Params().add(to_string(t)));
  if (r.rows() == 0 || r.is_null(0, 0)) return std::nullopt;
  return std::array<double, 4>{r.real(0, 0), r.real(0, 1), r.real(0, 2), r.real(0, 3)};
}

std::optional<std::array<std::string, 2>> PgFeatureReader::time_extent(FeatureTable t) const {
  const auto& s = feature_schema(t);
  if (s.time_column.empty()) return std::nullopt;
  const auto col = quoted_name(s.time_column);
  auto c = pool_.acquire();
  // min() and max() each read one end of the time index.
  const auto r = c->exec("SELECT traverse_iso(min(" + col + ")), traverse_iso(max(" + col +
                         ")) FROM " + quoted_name(to_string(t)));
  if (r.rows() == 0 || r.is_null(0, 0)) return std::nullopt;
  return std::array<std::string, 2>{r.text(0, 0), r.text(0, 1)};
}

std::uint64_t PgFeatureReader::generation() const {
  auto c = pool_.acquire();
  return pg::read_generation(*c);
}

}  // namespace traverse::db
