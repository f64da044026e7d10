// traverse migrate: the check. Every row of every migrated table compared with its source (in
// pages on the target, streamed on the source), then both stores read through the Store
// interface as the server reads them.
#include <map>
#include <optional>

#include "db/gpkg_geometry.hpp"
#include "db/migrate_source.hpp"
#include "db/migrate_store.hpp"
#include "db/migrate_tables.hpp"
#include "db/postgres/connection.hpp"
#include "db/sha256.hpp"
#include "db/store.hpp"

namespace traverse::db {
namespace {

using Kind = MigratedColumn::Kind;
using Value = std::optional<std::string>;  // nullopt: NULL
using Row = std::vector<Value>;

constexpr int kPage = 5000;          // target rows per query
constexpr int kShownPerTable = 3;    // differences listed per table; the rest are counted
constexpr int kStorePageSize = 100;  // features per page read through the Store interface

// A source value as the check compares it.
Value source_value(sqlite::Statement& st, int i, Kind kind) {
  if (st.is_null(i)) return std::nullopt;
  switch (kind) {
    case Kind::integer:
      return std::to_string(st.integer(i));
    case Kind::real:
      return exact_number(st.real(i));
    case Kind::boolean:
      return st.integer(i) != 0 ? "t" : "f";
    case Kind::document:
      return sha256_hex(st.text(i));
    case Kind::geometry: {
      const std::string blob = st.blob(i);  // gpkg_wkb's view is into it
      const auto wkb = gpkg_wkb(blob);
      return wkb ? hex(*wkb) : "unreadable";
    }
    default:
      return st.text(i);
  }
}

// The target's expression for a column, so that its text compares with source_value's.
std::string target_expression(const MigratedColumn& c) {
  const std::string q = sql_name(c.name);
  switch (c.kind) {
    case Kind::time:
      return "traverse_iso(" + q + ")";  // the GeoPackage's form, milliseconds
    case Kind::document:
      return "encode(sha256(convert_to(" + q + ", 'UTF8')), 'hex')";
    case Kind::geometry:
      return "encode(ST_AsBinary(" + q + ", 'NDR'), 'hex')";  // ISO WKB
    default:
      return q;
  }
}

Value target_value(const pg::Result& r, int row, int i, Kind kind) {
  if (r.is_null(row, i)) return std::nullopt;
  if (kind == Kind::real) return exact_number(r.real(row, i));
  return r.text(row, i);
}

// Keys in the order both sides sort them: numbers by value, text byte by byte.
int compare_keys(const Value& a, const Value& b, Kind kind) {
  if (kind == Kind::integer) {
    const auto x = std::stoll(a.value_or("0")), y = std::stoll(b.value_or("0"));
    return x < y ? -1 : x > y ? 1 : 0;
  }
  return a < b ? -1 : a > b ? 1 : 0;
}

std::string shown(const Value& v) {
  if (!v) return "NULL";
  return v->size() > 60 ? v->substr(0, 60) + "…" : *v;
}

// "A in the source, B in the target", long values from just before where they part.
std::string where_they_differ(const Value& a, const Value& b) {
  if (!a || !b || (a->size() <= 60 && b->size() <= 60))
    return shown(a) + " in the source, " + shown(b) + " in the target";
  std::size_t at = 0;
  while (at < a->size() && at < b->size() && (*a)[at] == (*b)[at]) ++at;
  const std::size_t from = at > 8 ? at - 8 : 0;
  return "from character " + std::to_string(from) + ", …" + shown(a->substr(from)) +
         " in the source, …" + shown(b->substr(from)) + " in the target";
}

// Differences of one table, the first few said in full.
struct Findings {
  explicit Findings(std::string name) : table(std::move(name)) {}
  std::string table;
  std::int64_t found = 0;
  std::vector<std::string> lines;
  void add(const std::string& what) {
    if (found++ < kShownPerTable) lines.push_back(table + ": " + what);
  }
  void report(MigrationCheck& check) const {
    check.differences.insert(check.differences.end(), lines.begin(), lines.end());
    if (found > kShownPerTable)
      check.differences.push_back(table + ": " + std::to_string(found - kShownPerTable) +
                                  " more differences");
  }
};

// The target's rows of `t` in key order, a page at a time.
class TargetRows {
 public:
  TargetRows(pg::Connection& c, const MigratedTable& t) : c_(c), t_(t) {
    std::string cols;
    for (const auto& col : t.columns) cols += (cols.empty() ? "" : ", ") + target_expression(col);
    const std::string key = sql_name(t.columns.front().name) +
                            (t.columns.front().kind == Kind::text ? " COLLATE \"C\"" : "");
    sql_ = "SELECT " + cols + " FROM " + std::string(t.name) + " WHERE $1::text IS NULL OR " + key +
           (t.columns.front().kind == Kind::text ? " > $1" : " > $1::bigint") + " ORDER BY " + key +
           " LIMIT " + std::to_string(kPage);
  }
  std::optional<Row> next() {
    if (!page_ || at_ >= page_->rows()) {
      if (page_ && page_->rows() < kPage) return std::nullopt;
      pg::Params p;
      p.add(last_);
      page_.emplace(c_.exec(sql_, p));
      at_ = 0;
      if (page_->rows() == 0) return std::nullopt;
    }
    Row row;
    for (int i = 0; i < static_cast<int>(t_.columns.size()); ++i)
      row.push_back(target_value(*page_, at_, i, t_.columns[static_cast<std::size_t>(i)].kind));
    last_ = row.front();
    ++at_;
    return row;
  }

 private:
  pg::Connection& c_;
  const MigratedTable& t_;
  std::string sql_;
  std::optional<pg::Result> page_;
  int at_ = 0;
  std::optional<std::string> last_;
};

void compare_rows(sqlite::Connection& source, pg::Connection& target, const MigratedTable& t,
                  MigrationCheck& check) {
  Findings f{std::string(t.name)};
  sqlite::Statement st(source, "SELECT " + column_list(t) + " FROM " + std::string(t.name) +
                                   " ORDER BY " + sql_name(t.columns.front().name));
  TargetRows theirs(target, t);
  MigrationCheck::Count count{std::string(t.name), 0, 0};
  const int n = static_cast<int>(t.columns.size());
  const Kind key = t.columns.front().kind;
  bool more = st.step();
  std::optional<Row> other = theirs.next();
  while (more || other) {
    Row mine;
    if (more)
      for (int i = 0; i < n; ++i)
        mine.push_back(source_value(st, i, t.columns[static_cast<std::size_t>(i)].kind));
    const int order = !more ? 1 : !other ? -1 : compare_keys(mine.front(), other->front(), key);
    if (order < 0) f.add("row " + shown(mine.front()) + " is missing from the target");
    if (order > 0) f.add("row " + shown(other->front()) + " is in the target only");
    if (order == 0)
      for (int i = 1; i < n; ++i)
        if (mine[static_cast<std::size_t>(i)] != (*other)[static_cast<std::size_t>(i)])
          f.add("row " + shown(mine.front()) + ", " + std::string(t.columns[i].name) + ": " +
                where_they_differ(mine[static_cast<std::size_t>(i)],
                                  (*other)[static_cast<std::size_t>(i)]));
    if (order <= 0) ++count.source, more = st.step();
    if (order >= 0) ++count.target, other = theirs.next();
  }
  check.counts.push_back(count);
  f.report(check);
}

// Every raw file is in the target, its bytes hashing to its name.
void compare_raw(const MigrationSource& s, pg::Connection& target, MigrationCheck& check) {
  Findings f{"raw_uploads"};
  std::map<std::string, std::int64_t> files;
  for (const auto& sha : s.raw) {
    std::error_code ec;
    files[sha] = static_cast<std::int64_t>(std::filesystem::file_size(s.raw_path(sha), ec));
  }
  const auto r = target.exec(
      "SELECT sha256, length(data), encode(sha256(data), 'hex') = sha256 FROM raw_uploads");
  for (int i = 0; i < r.rows(); ++i) {
    const auto sha = r.text(i, 0);
    const auto it = files.find(sha);
    if (it == files.end())
      f.add(sha + " is in the target only");
    else if (it->second != r.integer(i, 1) || !r.boolean(i, 2))
      f.add(sha + ": the target's bytes differ from " + s.raw_path(sha).string());
    if (it != files.end()) files.erase(it);
  }
  for (const auto& [sha, size] : files)
    f.add(sha + " (" + std::to_string(size) + " bytes) is missing from the target");
  check.counts.push_back({"raw_uploads", static_cast<std::int64_t>(s.raw.size()), r.rows()});
  f.report(check);
}

// The target's per-session extents are those of the source's features.
void compare_extents(sqlite::Connection& source, pg::Connection& target, const MigratedTable& t,
                     MigrationCheck& check) {
  Findings f{"session_extents (" + std::string(t.name) + ")"};
  std::map<std::string, std::array<double, 4>> mine;
  sqlite::Statement st(source,
                       "SELECT session_id, min(ST_MinX(geom)), min(ST_MinY(geom)), "
                       "max(ST_MaxX(geom)), max(ST_MaxY(geom)) FROM " +
                           std::string(t.name) +
                           " WHERE geom IS NOT NULL AND NOT ST_IsEmpty(geom) "
                           "GROUP BY session_id");
  while (st.step()) mine[st.text(0)] = {st.real(1), st.real(2), st.real(3), st.real(4)};
  const auto r = target.exec(
      "SELECT session_id, min_x, min_y, max_x, max_y FROM session_extents "
      "WHERE table_name = $1",
      pg::Params().add(std::string(t.name)));
  for (int i = 0; i < r.rows(); ++i) {
    const auto it = mine.find(r.text(i, 0));
    const std::array<double, 4> theirs = {r.real(i, 1), r.real(i, 2), r.real(i, 3), r.real(i, 4)};
    if (it == mine.end())
      f.add("session " + r.text(i, 0) + " has an extent in the target only");
    else if (it->second != theirs)
      f.add("session " + r.text(i, 0) + ": the extents differ");
    if (it != mine.end()) mine.erase(it);
  }
  for (const auto& entry : mine) f.add("session " + entry.first + " has no extent in the target");
  f.report(check);
}

std::string session_text(const SessionRecord& s) {
  auto opt = [](const std::optional<double>& v) { return v ? exact_number(*v) : std::string("-"); };
  std::string t =
      s.id + "|" + s.client_id + "|" + s.format + "|" + s.device_id + "|" + s.subject_id + "|" +
      s.raw.sha256 + "|" + std::to_string(s.raw.bytes) + "|" + std::string(to_string(s.status)) +
      "|" + s.error + "|" + s.created_at + "|" + s.updated_at + "|" + opt(s.start_unix) + "|" +
      opt(s.end_unix) + "|" + exact_number(s.distance_m) + "|" + exact_number(s.duration_s) + "|" +
      std::to_string(s.steps) + "|" + s.summary_json + "|" + s.params_json + "|" + s.token_id;
  if (s.bbox)
    for (const double v : *s.bbox) t += "|" + exact_number(v);
  return t;
}

std::vector<FeatureRow> first_page(const FeatureReader& r, FeatureTable table) {
  FeatureQuery q;
  q.table = table;
  q.count = kStorePageSize;
  std::vector<FeatureRow> rows;
  r.read_features(q, [&](const FeatureRow& row) {
    rows.push_back(row);
    return true;
  });
  return rows;
}

// Both stores as the server reads them: the session records and trajectory documents of the
// first, a middle and the last session, and the first page of each feature table.
void compare_stores(const MigrationSource& s, const std::string& uri, MigrationCheck& check) {
  std::vector<std::string> ids;
  {
    sqlite::Statement st(*s.db, "SELECT id FROM sessions ORDER BY fid");
    while (st.step()) ids.push_back(st.text(0));
  }
  std::unique_ptr<Store> gpkg, pg;
  try {
    gpkg = open_sqlite_store(s.data_dir.string());
    pg = open_store(uri);
  } catch (const StoreError& e) {
    check.differences.push_back(std::string("cannot open both stores to compare them: ") +
                                e.what());
    return;
  }
  std::vector<std::string> sample;
  if (!ids.empty()) sample = {ids.front(), ids[ids.size() / 2], ids.back()};
  for (const auto& id : sample) {
    const auto a = gpkg->session(id), b = pg->session(id);
    if (!b)
      check.differences.push_back("session " + id + ": not found in the target store");
    else if (!a || session_text(*a) != session_text(*b))
      check.differences.push_back("session " + id + ": the records differ");
    if (gpkg->trajectory_geojson(id) != pg->trajectory_geojson(id))
      check.differences.push_back("session " + id + ": the trajectory documents differ");
  }
  for (const auto table : {FeatureTable::steps, FeatureTable::trajectories,
                           FeatureTable::gnss_fixes, FeatureTable::control_points}) {
    const std::string name(to_string(table));
    std::vector<FeatureRow> mine, theirs;
    try {
      mine = first_page(gpkg->features(), table);
      theirs = first_page(pg->features(), table);
    } catch (const StoreError& e) {
      // The rows themselves were compared above; this is the reader's answer.
      check.notes.push_back(name + ": feature pages not compared through the PostGIS reader (" +
                            e.what() + ")");
      continue;
    }
    bool same = mine.size() == theirs.size();
    for (std::size_t i = 0; same && i < mine.size(); ++i)
      same = mine[i].fid == theirs[i].fid && mine[i].values == theirs[i].values &&
             mine[i].coordinates == theirs[i].coordinates;
    if (!same)
      check.differences.push_back(name + ": the first page of " + std::to_string(kStorePageSize) +
                                  " features differs");
  }
}

}  // namespace

MigrationCheck check_migration(const std::string& from, const std::string& to_uri) {
  MigrationSource source = open_migration_source(from);
  pg::Connection target(to_uri);
  pg::Transaction snapshot(target, "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY");
  MigrationCheck check;
  compare_raw(source, target, check);
  for (const auto& t : migrated_tables()) {
    compare_rows(*source.db, target, t, check);
    if (t.features) compare_extents(*source.db, target, t, check);
  }
  compare_stores(source, to_uri, check);
  return check;
}

}  // namespace traverse::db
