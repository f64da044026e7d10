// The feature reader over a store of 1 million steps (200 walks of 5,000 steps across a 10 km
// city): a bbox page, its count, a deep page and a session page, each the median of 50 runs.
// Then the PostGIS reader over 10 million steps (2,000 walks) the same way. Target: a bbox page
// answers in under 20 ms on both.
//
//   feature_query_bench [DIR] [--postgres URI | --no-postgres]
//     DIR: the GeoPackage store is built once there (default: a temp directory) and reused.
//     --postgres URI: the PostGIS store in that (empty, or earlier filled by the bench)
//     database; without it the bench starts its own cluster with tests/pg_cluster.py and stops
//     it at the end. Without PostgreSQL the PostGIS part is skipped, and says so.
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "db/postgres/connection.hpp"
#include "db/postgres/feature_reader.hpp"
#include "db/postgres/feature_sql.hpp"
#include "db/postgres/schema.hpp"
#include "db/sqlite_feature_reader.hpp"
#include "db/store.hpp"

namespace {

using namespace traverse::db;

constexpr int kSessions = 200, kStepsPerSession = 5000;
constexpr int kPgSessions = 2000;              // 10 million steps in the PostGIS store
constexpr double kLon0 = 6.58, kLat0 = 46.49;  // south-west corner
constexpr double kMetresPerDegLat = 111320.0;
const double kMetresPerDegLon = kMetresPerDegLat * std::cos(46.53 * M_PI / 180.0);
constexpr double kSide = 10000.0;  // m

SessionResult walk(std::mt19937& rng, int session) {
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> turn(0, 0.08);
  SessionResult r;
  double x = u(rng) * kSide, y = u(rng) * kSide, heading = u(rng) * 2 * M_PI;
  const double t0 = 1.7e9 + session * 3600.0;
  auto lonlat = [](double px, double py) {
    return std::array<double, 2>{kLon0 + px / kMetresPerDegLon, kLat0 + py / kMetresPerDegLat};
  };
  const auto start = lonlat(x, y);
  r.trajectory.coordinates.push_back({start[0], start[1], 400});
  static const char* kMotions[] = {"forward", "forward", "forward", "turning", "stairs_up"};
  for (int i = 0; i < kStepsPerSession; ++i) {
    heading += turn(rng);
    x += 0.7 * std::sin(heading), y += 0.7 * std::cos(heading);
    // Walls of the city: turn back inside.
    if (x < 0 || x > kSide) x = std::clamp(x, 0.0, kSide), heading = -heading;
    if (y < 0 || y > kSide) y = std::clamp(y, 0.0, kSide), heading = M_PI - heading;
    StepRow s;
    s.index = i;
    s.t = 0.5 * i;
    s.time_unix = t0 + s.t;
    const auto p = lonlat(x, y);
    s.lon = p[0], s.lat = p[1], s.alt = 400 + 0.01 * i;
    s.length_m = 0.7;
    s.frequency_hz = 1.8 + 0.4 * u(rng);
    s.azimuth_deg = std::fmod(heading * 180 / M_PI + 720, 360);
    s.azimuth_source = "fused";
    s.motion = kMotions[i % 5];
    s.vertical_mode = "level";
    s.disturbed = i % 7 == 0;
    s.sigma_e_m = s.sigma_n_m = 0.5 + 0.001 * i;
    s.altitude_m = s.alt;
    s.floor = 0;
    r.trajectory.coordinates.push_back({s.lon, s.lat, s.alt});
    r.steps.push_back(std::move(s));
  }
  r.trajectory.start_unix = t0;
  r.trajectory.end_unix = t0 + 0.5 * kStepsPerSession;
  r.trajectory.steps = kStepsPerSession;
  r.trajectory.distance_m = 0.7 * kStepsPerSession;
  r.trajectory.duration_s = 0.5 * kStepsPerSession;
  return r;
}

void build(Store& store) {
  std::mt19937 rng(42);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kSessions; ++i) {
    NewSession s;
    s.format = "native";
    s.device_id = "bench";
    s.client_id = "bench-" + std::to_string(i);
    s.raw = store.put_raw("feature query bench session " + std::to_string(i));
    store.create_session(s);
    const auto job = store.claim_job();
    if (!job) throw std::runtime_error("no job to claim");
    store.finish_job(*job, walk(rng, i));
    if ((i + 1) % 20 == 0)
      std::fprintf(stderr, "  %d/%d sessions written\n", i + 1, kSessions), std::fflush(stderr);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("built the store: %d steps in %.1f s\n", kSessions * kStepsPerSession, s);
}

double median_ms(int runs, const std::function<void()>& f) {
  std::vector<double> ms;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(ms.begin(), ms.begin() + runs / 2, ms.end());
  return ms[static_cast<std::size_t>(runs / 2)];
}

// Reads the page, touching every value so nothing is optimised away; returns the rows seen.
std::int64_t read_page(const FeatureReader& r, const FeatureQuery& q, double* checksum) {
  std::int64_t n = 0;
  r.read_features(q, [&](const FeatureRow& row) {
    ++n;
    *checksum +=
        static_cast<double>(row.fid) + (row.coordinates.empty() ? 0 : row.coordinates[0][0]);
    return true;
  });
  return n;
}

// Raw SQL on its own connection: for comparing formulations of the same query.
struct RawDb {
  sqlite3* db = nullptr;
  explicit RawDb(const std::string& path) {
    sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  }
  ~RawDb() { sqlite3_close(db); }
  std::int64_t rows(const std::string& sql) const {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
      std::printf("  cannot prepare: %s\n", sqlite3_errmsg(db));
      return -1;
    }
    std::int64_t n = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
      ++n;
      sqlite3_column_blob(st, sqlite3_column_count(st) - 1);
    }
    sqlite3_finalize(st);
    return n;
  }
  void plan(const std::string& sql) const {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, ("EXPLAIN QUERY PLAN " + sql).c_str(), -1, &st, nullptr) !=
        SQLITE_OK)
      return;
    while (sqlite3_step(st) == SQLITE_ROW)
      std::printf("      %s\n", reinterpret_cast<const char*>(sqlite3_column_text(st, 3)));
    sqlite3_finalize(st);
  }
};

// The SQL with its arguments written in, for EXPLAIN and the raw comparisons only.
std::string inline_args(const FeatureSql& q) {
  std::string out;
  std::size_t arg = 0;
  for (const char c : q.sql) {
    if (c != '?' || arg >= q.args.size()) {
      out += c;
      continue;
    }
    const auto& a = q.args[arg++];
    if (const auto* i = std::get_if<std::int64_t>(&a))
      out += std::to_string(*i);
    else if (const auto* d = std::get_if<double>(&a)) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", *d);
      out += buf;
    } else
      out += "'" + std::get<std::string>(a) + "'";
  }
  return out;
}

struct Case {
  const char* name;
  const FeatureQuery* q;
  bool count;
};

// Each case's median of kRuns at the reader, then its plan.
constexpr int kRuns = 50;
void time_cases(const FeatureReader& reader, const std::vector<Case>& cases, double* checksum,
                const std::function<void(const FeatureQuery&, bool count)>& plan) {
  for (const auto& c : cases) {
    std::int64_t n = 0;
    const double ms = median_ms(kRuns, [&] {
      n = c.count ? reader.count_features(*c.q) : read_page(reader, *c.q, checksum);
    });
    std::printf("  %-44s %8.2f ms  (%lld %s)\n", c.name, ms, static_cast<long long>(n),
                c.count ? "counted" : "rows");
    plan(*c.q, c.count);
  }
}

// 1 km x 1 km in the middle of the 10 km x 10 km city: 1 % of the area.
FeatureQuery middle_box() {
  FeatureQuery q;
  const double lon_c = kLon0 + 0.5 * kSide / kMetresPerDegLon,
               lat_c = kLat0 + 0.5 * kSide / kMetresPerDegLat;
  const double dlon = 500 / kMetresPerDegLon, dlat = 500 / kMetresPerDegLat;
  q.filter.kind = Filter::Kind::bbox;
  q.filter.bbox = {lon_c - dlon, lat_c - dlat, lon_c + dlon, lat_c + dlat};
  q.count = 1000;
  return q;
}

// The cases both stores are timed on, for the session `session_id`; `in_bbox`: the rows the
// middle box holds (its last page starts 1,000 before).
struct Queries {
  FeatureQuery bbox_page = middle_box(), bbox_sorted, bbox_deep, deep_page, session_page,
               session_deep;
  Queries(const std::string& session_id, std::int64_t in_bbox) {
    bbox_sorted = bbox_page;
    bbox_sorted.sort = {{"time", true}};
    bbox_deep = bbox_page;
    bbox_deep.start_index = std::max<std::int64_t>(0, in_bbox - 1000);
    deep_page.start_index = 100000;
    deep_page.count = 1000;
    session_page.session_id = session_id;
    session_page.count = 1000;
    session_deep = session_page;
    session_deep.start_index = 4000;
    std::printf("bbox %.5f,%.5f,%.5f,%.5f holds %lld steps\n", bbox_page.filter.bbox[0],
                bbox_page.filter.bbox[1], bbox_page.filter.bbox[2], bbox_page.filter.bbox[3],
                static_cast<long long>(in_bbox));
  }
  std::vector<Case> cases() const {
    return {
        {"bbox page (1,000 steps, fid order)", &bbox_page, false},
        {"bbox count", &bbox_page, true},
        {"bbox page sorted by time desc", &bbox_sorted, false},
        {"bbox last page", &bbox_deep, false},
        {"deep page (start_index 100,000, no filter)", &deep_page, false},
        {"session page (1,000 of 5,000)", &session_page, false},
        {"session page at start_index 4,000", &session_deep, false},
        {"session count", &session_page, true},
    };
  }
};

void other_reads(const FeatureReader& reader, std::int64_t fid, double* checksum) {
  std::printf("\nother reads:\n");
  const double fid_ms = median_ms(kRuns, [&] {
    *checksum += static_cast<double>(reader.feature(FeatureTable::steps, fid)->fid);
  });
  std::printf("  %-44s %8.3f ms\n", ("feature(steps, " + std::to_string(fid) + ")").c_str(),
              fid_ms);
  const double ext_ms =
      median_ms(kRuns, [&] { *checksum += (*reader.extent(FeatureTable::steps))[0]; });
  std::printf("  %-44s %8.3f ms\n", "extent(steps)", ext_ms);
  const double text_ms = median_ms(5, [&] {
    *checksum += static_cast<double>(reader.time_extent(FeatureTable::steps)->at(0).size());
  });
  std::printf("  %-44s %8.2f ms  (median of 5; min and max over the time index)\n",
              "time_extent(steps)", text_ms);
}

// Readers at once (the WFS load), each reading bbox pages.
void concurrent_readers(const FeatureReader& reader, const FeatureQuery& page,
                        std::initializer_list<int> counts) {
  for (const int threads : counts) {
    constexpr int kPerThread = 20;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i)
      pool.emplace_back([&] {
        double local = 0;
        for (int k = 0; k < kPerThread; ++k) read_page(reader, page, &local);
      });
    for (auto& t : pool) t.join();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%2d concurrent readers: %6.1f bbox pages/s (%.1f ms per page per reader)\n",
                threads, threads * kPerThread / s, 1000 * s / kPerThread);
  }
}

// --- PostGIS -----------------------------------------------------------------------------------

// The walks written by the database itself (generate_series), not by 10 million client inserts:
// each of kStepsPerSession steps from a start and heading of its own, weaving, turned back at
// the city's walls (a triangle wave), one walk after the other so that a walk's steps are a run
// of fids as the store writes them. The indexes are dropped for the insert and rebuilt after
// from their own definitions (schema.cpp's); then VACUUM ANALYZE: the planner's statistics, and
// the visibility map.
std::string fill_sql() {
  const std::string sessions = std::to_string(kPgSessions - 1);
  const std::string steps = std::to_string(kStepsPerSession - 1);
  char origin[200];
  std::snprintf(origin, sizeof origin, "%.17g + x / %.17g, %.17g + y / %.17g", kLon0,
                kMetresPerDegLon, kLat0, kMetresPerDegLat);
  return R"SQL(
INSERT INTO raw_uploads (sha256, bytes, data) VALUES (repeat('b', 64), 1, 'x');
INSERT INTO sessions (id, client_id, format, device_id, raw_sha256, raw_bytes, status,
                      created_at, updated_at, steps)
  SELECT 'bench-' || s, 'bench-' || s, 'native', 'bench', repeat('b', 64), 1, 'done', now(),
         now(), )SQL" +
         std::to_string(kStepsPerSession) + R"SQL(
  FROM generate_series(0, )SQL" +
         sessions + R"SQL() s;
CREATE TEMP TABLE bench_indexes AS
  SELECT indexname, indexdef FROM pg_indexes WHERE tablename = 'steps' AND indexname <> 'steps_pkey';
DO $$ DECLARE r record; BEGIN
  FOR r IN SELECT * FROM bench_indexes LOOP EXECUTE 'DROP INDEX ' || quote_ident(r.indexname); END LOOP;
END $$;
INSERT INTO steps (geom, session_id, "index", t, time, length_m, frequency_hz, azimuth_deg,
                   azimuth_source, motion, disturbed, sigma_e_m, sigma_n_m, rho_en, altitude_m,
                   vertical_mode, floor, altitude_datum)
SELECT ST_SetSRID(ST_MakePoint()SQL" +
         origin + R"SQL(, 400 + 0.01 * i), 4326),
       'bench-' || s, i, 0.5 * i, to_timestamp(round((1.7e9 + s * 3600 + 0.5 * i) * 1000) / 1000),
       0.7, 1.8 + 0.4 * random(), degrees(w.h0)::numeric % 360, 'fused',
       (ARRAY['forward', 'forward', 'forward', 'turning', 'stairs_up'])[i % 5 + 1], i % 7 = 0,
       0.5 + 0.001 * i, 0.5 + 0.001 * i, 0, 400 + 0.01 * i, 'level', 0, 'start'
FROM generate_series(0, )SQL" +
         sessions + R"SQL() s,
     LATERAL (SELECT mod(s * 7919, 10000) + 0.5 AS x0, mod(s * 104729, 10000) + 0.5 AS y0,
                     s * 2.399963 AS h0) w,
     generate_series(0, )SQL" +
         steps + R"SQL() i,
     LATERAL (SELECT w.x0 + 0.7 * i * sin(w.h0) + 30 * sin(i / 40.0) AS vx,
                     w.y0 + 0.7 * i * cos(w.h0) + 30 * cos(i / 55.0) AS vy) v,
     LATERAL (SELECT 10000 - abs(10000 - (v.vx - 20000 * floor(v.vx / 20000))) AS x,
                     10000 - abs(10000 - (v.vy - 20000 * floor(v.vy / 20000))) AS y) p;
SET maintenance_work_mem = '512MB';
DO $$ DECLARE r record; BEGIN
  FOR r IN SELECT * FROM bench_indexes LOOP EXECUTE r.indexdef; END LOOP;
END $$;
INSERT INTO session_extents
  SELECT session_id, 'steps', min(ST_X(geom)), min(ST_Y(geom)), max(ST_X(geom)), max(ST_Y(geom))
  FROM steps GROUP BY session_id;
UPDATE traverse_generation SET n = n + 1;
)SQL";
}

pg::Params params_of(const FeatureSql& q) {
  pg::Params p;
  for (const auto& a : q.args) std::visit([&](const auto& v) { p.add(v); }, a);
  return p;
}

// A cluster of the bench's own (tests/pg_cluster.py), stopped and removed at the end.
struct OwnCluster {
  std::filesystem::path dir;
  ~OwnCluster() {
    if (dir.empty()) return;
    const std::string stop = "/usr/bin/python3 " TRAVERSE_SOURCE_DIR "/tests/pg_cluster.py stop " +
                             dir.string() + " >/dev/null 2>&1";
    if (std::system(stop.c_str()) != 0) std::fprintf(stderr, "could not stop %s\n", dir.c_str());
  }
};

int postgis_part(std::optional<std::string> uri) {
  std::printf("\n--- PostGIS: %d walks of %d steps ---\n", kPgSessions, kStepsPerSession);
  OwnCluster own;
  if (!uri) {
    own.dir = std::filesystem::temp_directory_path() /
              ("traverse-feature-query-bench-pg-" + std::to_string(::getpid()));
    const std::string start = "/usr/bin/python3 " TRAVERSE_SOURCE_DIR
                              "/tests/pg_cluster.py start " +
                              own.dir.string() + " >/dev/null 2>" + own.dir.string() + ".log";
    const int rc = std::system(start.c_str());
    std::ifstream in(own.dir / "uri");
    std::string admin;
    if (rc != 0 || !std::getline(in, admin) || admin.empty()) {
      std::ifstream log(own.dir.string() + ".log");
      std::string why((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
      std::printf("PostGIS part skipped: no PostgreSQL cluster could be started (%s)\n",
                  why.empty() ? "see tests/pg_cluster.py" : why.c_str());
      std::filesystem::remove(own.dir.string() + ".log");
      return 0;
    }
    std::filesystem::remove(own.dir.string() + ".log");
    pg::Connection(admin).exec("CREATE DATABASE bench TEMPLATE traverse_template");
    uri = admin.substr(0, admin.rfind('/') + 1) + "bench";
    std::printf("a cluster of its own in %s (tests/pg_cluster.py), database bench\n",
                own.dir.c_str());
  }
  try {
    pg::Connection c(*uri);
    pg::apply_migrations(c);
    const auto have = c.exec("SELECT count(*) FROM steps").integer(0, 0);
    const std::int64_t want = std::int64_t{kPgSessions} * kStepsPerSession;
    if (have == 0) {
      std::printf("filling %s with %lld steps in SQL (once)\n", pg::redacted(*uri).c_str(),
                  static_cast<long long>(want));
      std::fflush(stdout);
      const auto t0 = std::chrono::steady_clock::now();
      c.exec_script(fill_sql());       // one transaction
      c.exec("VACUUM ANALYZE steps");  // outside it
      std::printf("filled in %.1f s\n",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    } else if (have != want) {
      std::fprintf(stderr, "%s holds %lld steps, not a bench store: use an empty database\n",
                   pg::redacted(*uri).c_str(), static_cast<long long>(have));
      return 2;
    } else {
      std::printf("reusing the store in %s\n", pg::redacted(*uri).c_str());
    }
    std::printf(
        "steps: %s on disk with its indexes\n",
        c.exec("SELECT pg_size_pretty(pg_total_relation_size('steps'))").text(0, 0).c_str());

    pg::Pool pool(*uri, 16);
    const PgFeatureReader reader(pool);
    double checksum = 0;
    const Queries queries("bench-" + std::to_string(kPgSessions / 2),
                          reader.count_features(middle_box()));
    const auto cases = queries.cases();
    std::printf("\nmedian of %d runs at the PostGIS reader (Release):\n", kRuns);
    time_cases(reader, cases, &checksum, [&](const FeatureQuery& q, bool count) {
      const auto sql = count ? pg::feature_count_sql(q) : pg::feature_select_sql(q);
      const auto plan = c.exec("EXPLAIN (COSTS OFF) " + sql.sql, params_of(sql));
      for (int i = 0; i < plan.rows(); ++i) std::printf("      %s\n", plan.text(i, 0).c_str());
    });
    {
      const auto sql = pg::feature_select_sql(queries.bbox_page);
      const auto plan = c.exec("EXPLAIN (ANALYZE, BUFFERS) " + sql.sql, params_of(sql));
      std::printf("\nthe bbox page, EXPLAIN ANALYZE:\n");
      for (int i = 0; i < plan.rows(); ++i) std::printf("  %s\n", plan.text(i, 0).c_str());
    }
    other_reads(reader, 5000000, &checksum);
    // 16: the pool's connections.
    concurrent_readers(reader, queries.bbox_page, {1, 4, 16});
    std::printf("(checksum %.1f)\n", checksum);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "PostGIS part failed: %s\n", e.what());
    return 1;
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::optional<std::string> pg_uri;
  bool postgis = true, bad = false, help = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--postgres" && i + 1 < args.size())
      pg_uri = args[++i];
    else if (args[i] == "--no-postgres")
      postgis = false;
    else if (args[i] == "-h" || args[i] == "--help")
      help = true;
    else if (!args[i].empty() && args[i][0] == '-')
      bad = true;
  }
  std::erase_if(args,
                [&](const std::string& a) { return a[0] == '-' || (pg_uri && a == *pg_uri); });
  if (help || bad || args.size() > 1) {
    std::printf(
        "usage: feature_query_bench [DIR] [--postgres URI | --no-postgres]\n"
        "Times the feature reader over a store of %d walks of %d steps (1 million): a bbox page\n"
        "of 1,000 steps, its count, a deep page, a session page, the time extent; medians of 50\n"
        "runs. DIR keeps the store for later runs (default: a directory in the temp dir).\n"
        "Then the PostGIS reader over %d walks (10 million steps), in the database URI (empty,\n"
        "or filled by an earlier run) or in a cluster of its own (tests/pg_cluster.py).\n"
        "Target: a bbox page in under 20 ms.\n",
        kSessions, kStepsPerSession, kPgSessions);
    return help && !bad ? 0 : 2;
  }
  const std::filesystem::path dir =
      !args.empty() ? std::filesystem::path(args[0])
                    : std::filesystem::temp_directory_path() / "traverse-feature-query-bench";
  auto store = open_sqlite_store(dir.string());
  const auto have = store->count_features("steps", "");
  if (have != std::int64_t{kSessions} * kStepsPerSession) {
    if (have != 0) {
      std::fprintf(stderr, "%s holds %lld steps, not a bench store: use an empty directory\n",
                   dir.c_str(), static_cast<long long>(have));
      return 2;
    }
    std::printf("building the store in %s (once)\n", dir.c_str());
    build(*store);
  } else {
    std::printf("reusing the store in %s\n", dir.c_str());
  }
  const auto& reader = store->features();
  const auto gpkg = (dir / "traverse.gpkg").string();
  std::printf("file: %.0f MB\n", static_cast<double>(std::filesystem::file_size(gpkg)) / 1e6);

  double checksum = 0;

  std::string session_id;
  {
    auto page = store->sessions(SessionQuery{});
    if (page.sessions.empty()) return 2;
    session_id = page.sessions[page.sessions.size() / 2].id;
  }
  const Queries queries(session_id, reader.count_features(middle_box()));
  const FeatureQuery& bbox_page = queries.bbox_page;
  const auto cases = queries.cases();
  RawDb raw(gpkg);
  std::printf("\nmedian of %d runs (Release):\n", kRuns);
  time_cases(reader, cases, &checksum, [&](const FeatureQuery& q, bool count) {
    raw.plan(inline_args(count ? feature_count_sql(q) : feature_select_sql(q)));
  });

  other_reads(reader, 500000, &checksum);

  // The same bbox page written two ways, on a plain connection (no geometry refinement).
  std::printf("\nbbox page formulations (raw SQL, median of %d):\n", kRuns);
  const auto& b = bbox_page.filter.bbox;
  char where[400];
  std::snprintf(where, sizeof where,
                "maxx >= %.17g AND minx <= %.17g AND maxy >= %.17g AND miny <= %.17g", b[0], b[2],
                b[1], b[3]);
  const std::string cols = "s.fid, s.session_id, s.\"index\", s.t, s.time, s.length_m, s.geom";
  const std::string variants[][2] = {
      {"fid IN (SELECT id FROM rtree …) ORDER BY fid",
       "SELECT " + cols + " FROM steps s WHERE s.fid IN (SELECT id FROM rtree_steps_geom WHERE " +
           where + ") ORDER BY s.fid LIMIT 1000"},
      {"JOIN rtree … ORDER BY fid",
       "SELECT " + cols + " FROM rtree_steps_geom r JOIN steps s ON s.fid = r.id WHERE " + where +
           " ORDER BY s.fid LIMIT 1000"},
      {"JOIN rtree … ORDER BY r.id",
       "SELECT " + cols + " FROM rtree_steps_geom r JOIN steps s ON s.fid = r.id WHERE " + where +
           " ORDER BY r.id LIMIT 1000"},
  };
  for (const auto& v : variants) {
    std::int64_t n = 0;
    const double ms = median_ms(kRuns, [&] { n = raw.rows(v[1]); });
    std::printf("  %-44s %8.2f ms  (%lld rows)\n", v[0].c_str(), ms, static_cast<long long>(n));
    raw.plan(v[1]);
  }

  std::printf("\ndeep page formulations (raw SQL, median of %d):\n", kRuns);
  const std::string scols = "fid, session_id, \"index\", t, time, length_m, geom";
  const std::string deep[][2] = {
      {"ORDER BY fid LIMIT 1000 OFFSET 100000",
       "SELECT " + scols + " FROM steps ORDER BY fid LIMIT 1000 OFFSET 100000"},
      {"fid >= (SELECT fid … OFFSET 100000)",
       "SELECT " + scols +
           " FROM steps WHERE fid >= (SELECT fid FROM steps ORDER BY fid LIMIT 1 OFFSET 100000)"
           " ORDER BY fid LIMIT 1000"},
  };
  RawDb mapped(gpkg);
  sqlite3_exec(mapped.db, "PRAGMA mmap_size = 1073741824", nullptr, nullptr, nullptr);
  for (const auto& v : deep) {
    for (const RawDb* db : {&raw, &mapped}) {
      std::int64_t n = 0;
      const double ms = median_ms(kRuns, [&] { n = db->rows(v[1]); });
      std::printf("  %-44s %8.2f ms  (%lld rows%s)\n", v[0].c_str(), ms, static_cast<long long>(n),
                  db == &mapped ? ", mmap" : "");
    }
  }
  {
    std::int64_t n = 0;
    const double ms = median_ms(kRuns, [&] { n = mapped.rows(variants[0][1]); });
    std::printf("  %-44s %8.2f ms  (%lld rows, mmap)\n", "bbox page IN", ms,
                static_cast<long long>(n));
  }

  concurrent_readers(reader, bbox_page, {1, 4, 32});
  std::printf("(checksum %.1f)\n", checksum);
  if (postgis) return postgis_part(pg_uri);
  return 0;
}
