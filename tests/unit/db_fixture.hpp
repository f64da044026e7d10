#pragma once
// A fresh data directory per test under the system temp directory, a store on it, and a small
// reconstruction result to write.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "db/random_id.hpp"
#include "db/store.hpp"
#include "tests/pg_database.hpp"

namespace traverse::db::testing {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The backends every facet is tested on: the GeoPackage, and PostgreSQL/PostGIS on the cluster
// ctest starts (tests/pg_cluster.py; skipped with the reason when there is none).
enum class Backend { sqlite, postgres };
inline std::string backend_name(const ::testing::TestParamInfo<Backend>& info) {
  return info.param == Backend::sqlite ? "GeoPackage" : "PostgreSQL";
}
// After a TEST_P suite on StoreTest (or a fixture derived from it): runs it on both backends.
#define TRAVERSE_ON_EVERY_STORE(Suite)                                                    \
  INSTANTIATE_TEST_SUITE_P(Store, Suite,                                                  \
                           ::testing::Values(::traverse::db::testing::Backend::sqlite,    \
                                             ::traverse::db::testing::Backend::postgres), \
                           ::traverse::db::testing::backend_name)

class StoreFixture : public ::testing::Test {
 protected:
  void open(Backend backend) {
    backend_ = backend;
    dir_ = std::filesystem::temp_directory_path() / ("traverse-db-test-" + random_hex(12));
    if (backend == Backend::sqlite) {
      spec_ = dir_.string();
    } else {
      std::string why;
      const auto uri = traverse::testing::fresh_pg_database(&why);
      if (!uri) GTEST_SKIP() << "PostgreSQL store not tested: " << why;
      spec_ = *uri;
    }
    store_ = open_store(spec_);
  }
  void TearDown() override {
    store_.reset();
    if (std::getenv("TRAVERSE_KEEP_TEST_DIR")) {  // for looking at the file by hand
      std::printf("kept %s\n", spec_.c_str());
      return;
    }
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  void reopen() {
    store_.reset();
    store_ = open_store(spec_);
  }
  bool postgres() const { return backend_ == Backend::postgres; }
  // The first column of the first row of `sql` on the store's database, as text ("NULL" for
  // NULL, "<no row>" for none): what a GIS client opening the database directly would read.
  std::string sql_one(const std::string& sql) const;
  // The raw upload as the backend keeps it (the file under DIR/raw, or the raw_uploads row),
  // read past the store; nullopt when it is not there.
  std::optional<std::string> stored_raw(const std::string& sha256) const;
  int stored_raw_count() const;
  std::string gpkg() const { return (dir_ / "traverse.gpkg").string(); }

  // A queued session for these bytes.
  CreateResult upload(const std::string& bytes, const std::string& client_id = "",
                      const std::string& device = "dev-1") {
    NewSession s;
    s.client_id = client_id;
    s.format = "native";
    s.device_id = device;
    s.subject_id = "walker";
    s.raw = store_->put_raw(bytes);
    return store_->create_session(s);
  }

  Backend backend_ = Backend::sqlite;
  std::filesystem::path dir_;
  std::string spec_;  // the data directory or the database's URI
  std::unique_ptr<Store> store_;
};

inline std::optional<std::string> StoreFixture::stored_raw(const std::string& sha256) const {
  if (postgres()) {
    pg::Connection c(spec_);
    const auto r =
        c.exec("SELECT data FROM raw_uploads WHERE sha256 = $1", pg::Params().add(sha256));
    if (!r.rows()) return std::nullopt;
    return r.bytes(0, 0);
  }
  const auto file = dir_ / "raw" / sha256.substr(0, 2) / sha256;
  if (!std::filesystem::is_regular_file(file)) return std::nullopt;
  return slurp(file);
}

inline int StoreFixture::stored_raw_count() const {
  if (postgres()) return std::stoi(sql_one("SELECT count(*) FROM raw_uploads"));
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir_ / "raw"))
    if (e.is_regular_file()) ++files;
  return files;
}

// A test of every facet, on each backend (TEST_P, then TRAVERSE_ON_EVERY_STORE).
class StoreTest : public StoreFixture, public ::testing::WithParamInterface<Backend> {
 protected:
  void SetUp() override { open(GetParam()); }
};

// A test of the GeoPackage file itself.
class SqliteStoreTest : public StoreFixture {
 protected:
  void SetUp() override { open(Backend::sqlite); }
};

// `n` steps walking north-east from (lon0, lat0), with one fix and one control point.
inline SessionResult sample_result(int n, double lon0 = 6.56, double lat0 = 46.52) {
  SessionResult r;
  r.trajectory.coordinates.push_back({lon0, lat0, 400});
  for (int i = 0; i < n; ++i) {
    StepRow s;
    s.index = i;
    s.t = 0.5 * i;
    s.time_unix = 1.7e9 + s.t;
    s.lon = lon0 + 1e-5 * (i + 1);
    s.lat = lat0 + 1e-5 * (i + 1);
    s.alt = 400 + 0.1 * i;
    s.length_m = 0.7;
    s.frequency_hz = 2;
    s.azimuth_deg = 45;
    s.azimuth_source = "compass";
    s.motion = "forward";
    s.vertical_mode = "level";
    s.disturbed = i % 2 == 1;
    s.floor = i < 2 ? std::optional<int>() : std::optional<int>(0);
    r.steps.push_back(s);
    r.trajectory.coordinates.push_back({s.lon, s.lat, s.alt});
  }
  r.trajectory.start_unix = 1.7e9;
  r.trajectory.end_unix = 1.7e9 + 0.5 * n;
  r.trajectory.distance_m = 0.7 * n;
  r.trajectory.duration_s = 0.5 * n;
  r.trajectory.steps = n;
  FixRow f;
  f.t = 1;
  f.lon = lon0 + 2e-5, f.lat = lat0;
  f.h_acc_m = 4;
  f.accepted = true;
  f.reason = "ok";
  r.fixes.push_back(f);
  ControlPointRow c;
  c.lon = lon0, c.lat = lat0;
  c.name = "start";
  c.sigma_m = 0.1;
  r.control_points.push_back(c);
  r.summary_json = R"({"steps":)" + std::to_string(n) + "}";
  r.geojson = R"({"type":"FeatureCollection","features":[]})";
  return r;
}

}  // namespace traverse::db::testing

#include <sqlite3.h>

namespace traverse::db::testing {

// The first column of every row of `sql`, run on its own read-only connection, as text.
inline std::vector<std::string> query(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::vector<std::string> rows;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    ADD_FAILURE() << "cannot open " << path;
    return rows;
  }
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db);
  } else {
    while (sqlite3_step(st) == SQLITE_ROW) {
      const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
      rows.push_back(t ? t : "NULL");
    }
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return rows;
}

inline std::string query_one(const std::string& path, const std::string& sql) {
  auto rows = query(path, sql);
  return rows.empty() ? "<no row>" : rows.front();
}

}  // namespace traverse::db::testing

namespace traverse::db::testing {

inline std::string StoreFixture::sql_one(const std::string& sql) const {
  if (!postgres()) return query_one(gpkg(), sql);
  pg::Connection c(spec_);
  const auto r = c.exec(sql);
  if (!r.rows()) return "<no row>";
  return r.is_null(0, 0) ? "NULL" : r.text(0, 0);
}

}  // namespace traverse::db::testing
