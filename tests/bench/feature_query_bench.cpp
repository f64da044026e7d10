// The feature reader over a store of 1 million steps (200 walks of 5,000 steps across a 10 km
// city): a bbox page, its count, a deep page and a session page, each the median of 50 runs.
// Target: a bbox page answers in under 20 ms.
//
//   feature_query_bench [DIR]   the store is built once in DIR (default: a temp directory) and
//                               reused by later runs
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "db/sqlite_feature_reader.hpp"
#include "db/store.hpp"

namespace {

using namespace traverse::db;

constexpr int kSessions = 200, kStepsPerSession = 5000;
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

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2 || (argc == 2 && argv[1][0] == '-')) {
    std::printf(
        "usage: feature_query_bench [DIR]\n"
        "Times the feature reader over a store of %d walks of %d steps (1 million): a bbox page\n"
        "of 1,000 steps, its count, a deep page, a session page, the time extent; medians of 50\n"
        "runs. DIR keeps the store for later runs (default: a directory in the temp dir).\n"
        "Target: a bbox page in under 20 ms.\n",
        kSessions, kStepsPerSession);
    return argc == 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help") ? 0 : 2;
  }
  const std::filesystem::path dir =
      argc > 1 ? std::filesystem::path(argv[1])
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

  constexpr int kRuns = 50;
  double checksum = 0;

  // 1 km x 1 km in the middle of the 10 km x 10 km city: 1 % of the area.
  FeatureQuery bbox_page;
  const double lon_c = kLon0 + 0.5 * kSide / kMetresPerDegLon,
               lat_c = kLat0 + 0.5 * kSide / kMetresPerDegLat;
  const double dlon = 500 / kMetresPerDegLon, dlat = 500 / kMetresPerDegLat;
  bbox_page.filter.kind = Filter::Kind::bbox;
  bbox_page.filter.bbox = {lon_c - dlon, lat_c - dlat, lon_c + dlon, lat_c + dlat};
  bbox_page.count = 1000;

  FeatureQuery deep_page;
  deep_page.start_index = 100000;
  deep_page.count = 1000;

  FeatureQuery session_page;
  {
    auto page = store->sessions(SessionQuery{});
    if (page.sessions.empty()) return 2;
    session_page.session_id = page.sessions[page.sessions.size() / 2].id;
  }
  session_page.count = 1000;

  FeatureQuery session_deep = session_page;
  session_deep.start_index = 4000;

  FeatureQuery bbox_sorted = bbox_page;
  bbox_sorted.sort = {{"time", true}};

  FeatureQuery bbox_deep = bbox_page;  // the last page of the bbox
  const auto in_bbox = reader.count_features(bbox_page);
  bbox_deep.start_index = std::max<std::int64_t>(0, in_bbox - 1000);

  std::printf("bbox %.5f,%.5f,%.5f,%.5f holds %lld steps\n", bbox_page.filter.bbox[0],
              bbox_page.filter.bbox[1], bbox_page.filter.bbox[2], bbox_page.filter.bbox[3],
              static_cast<long long>(in_bbox));

  struct Case {
    const char* name;
    const FeatureQuery* q;
    bool count;
  };
  const Case cases[] = {
      {"bbox page (1,000 steps, fid order)", &bbox_page, false},
      {"bbox count", &bbox_page, true},
      {"bbox page sorted by time desc", &bbox_sorted, false},
      {"bbox last page", &bbox_deep, false},
      {"deep page (start_index 100,000, no filter)", &deep_page, false},
      {"session page (1,000 of 5,000)", &session_page, false},
      {"session page at start_index 4,000", &session_deep, false},
      {"session count", &session_page, true},
  };
  RawDb raw(gpkg);
  std::printf("\nmedian of %d runs (Release):\n", kRuns);
  for (const auto& c : cases) {
    std::int64_t n = 0;
    const double ms = median_ms(kRuns, [&] {
      n = c.count ? reader.count_features(*c.q) : read_page(reader, *c.q, &checksum);
    });
    std::printf("  %-44s %8.2f ms  (%lld %s)\n", c.name, ms, static_cast<long long>(n),
                c.count ? "counted" : "rows");
    raw.plan(inline_args(c.count ? feature_count_sql(*c.q) : feature_select_sql(*c.q)));
  }

  std::printf("\nother reads:\n");
  const double fid_ms =
      median_ms(kRuns, [&] { checksum += reader.feature(FeatureTable::steps, 500000)->fid; });
  std::printf("  %-44s %8.3f ms\n", "feature(steps, 500000)", fid_ms);
  const double ext_ms =
      median_ms(kRuns, [&] { checksum += (*reader.extent(FeatureTable::steps))[0]; });
  std::printf("  %-44s %8.3f ms\n", "extent(steps)", ext_ms);
  const double text_ms =
      median_ms(5, [&] { checksum += reader.time_extent(FeatureTable::steps)->at(0).size(); });
  std::printf("  %-44s %8.2f ms  (median of 5; min and max over the time index)\n",
              "time_extent(steps)", text_ms);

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

  // 32 readers at once (the WFS load), each reading bbox pages.
  for (const int threads : {1, 4, 32}) {
    constexpr int kPerThread = 20;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i)
      pool.emplace_back([&] {
        double local = 0;
        for (int k = 0; k < kPerThread; ++k) read_page(reader, bbox_page, &local);
      });
    for (auto& t : pool) t.join();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%2d concurrent readers: %6.1f bbox pages/s (%.1f ms per page per reader)\n",
                threads, threads * kPerThread / s, 1000 * s / kPerThread);
  }
  std::printf("(checksum %.1f)\n", checksum);
  return 0;
}
