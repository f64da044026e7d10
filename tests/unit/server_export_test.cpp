// export_session on a real store: each format's file holds this session's features only, in the
// requested CRS, and bad requests are refused with the parameter named.
#include <gtest/gtest.h>

#include <map>

#include <nlohmann/json.hpp>

#include "db_fixture.hpp"
#include "geo/crs.hpp"
#include "server/rest/export.hpp"

namespace traverse::server {
namespace {

using db::testing::query_one;
using db::testing::sample_result;

class ExportTest : public db::testing::StoreTest {
 protected:
  void SetUp() override {
    StoreTest::SetUp();
    if (IsSkipped()) return;
    scratch_ = dir_ / "scratch";
    std::filesystem::create_directories(scratch_);
    id_ = done_session("walk-a", 5);
    done_session("walk-b", 3);  // another session in the same store, never exported here
  }
  std::string done_session(const std::string& client_id, int steps) {
    const auto created = upload("bytes of " + client_id, client_id);
    auto job = store_->claim_job();
    EXPECT_TRUE(job && job->session_id == created.session.id);
    store_->finish_job(*job, sample_result(steps));
    return created.session.id;
  }
  ExportedFile run(ExportFormat f, const std::string& crs = "") {
    ExportRequest q;
    q.source = postgres() ? spec_ : gpkg();
    q.session_id = id_;
    q.format = f;
    q.crs = crs;
    q.temp_root = scratch_.string();
    return export_session(q);
  }
  // The ExportError's status and text of a refused export.
  std::pair<int, std::string> refused(ExportFormat f, const std::string& crs) {
    try {
      run(f, crs);
    } catch (const ExportError& e) {
      return {e.status(), e.what()};
    }
    return {0, "not refused"};
  }
  static int count(const std::string& text, const std::string& what) {
    int n = 0;
    for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
    return n;
  }
  // CSV rows (header first) split at commas; the fields used here hold no quoted commas.
  static std::vector<std::vector<std::string>> csv(const std::string& text) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) continue;
      rows.emplace_back();
      std::istringstream l(line);
      for (std::string cell; std::getline(l, cell, ',');) rows.back().push_back(cell);
    }
    return rows;
  }
  std::filesystem::path scratch_;
  std::string id_;
};

TEST(ExportNames, FormatsAndSessionIds) {
  EXPECT_EQ(export_format_from("shp"), ExportFormat::shp);
  EXPECT_EQ(export_format_from("geojson"), ExportFormat::geojson);
  EXPECT_FALSE(export_format_from("GPKG"));
  EXPECT_FALSE(export_format_from("json"));
  EXPECT_EQ(export_format_list(), "gpkg, gpx, kml, geojson, csv, fgb, shp");
  EXPECT_TRUE(is_session_id("0123456789abcdef0123456789abcdef"));
  EXPECT_FALSE(is_session_id("0123456789ABCDEF0123456789abcdef"));
  EXPECT_FALSE(is_session_id("0123456789abcdef0123456789abcde"));
  EXPECT_FALSE(is_session_id("0123456789abcdef012345678' OR '1"));
}

TEST_P(ExportTest, GeoPackageHasTheFourLayersOfThisSessionOnly) {
  const ExportedFile f = run(ExportFormat::gpkg);
  EXPECT_EQ(f.content_type, "application/geopackage+sqlite3");
  EXPECT_EQ(f.file_name, id_ + ".gpkg");
  ASSERT_EQ(f.bytes.substr(0, 16), std::string("SQLite format 3\0", 16));
  const std::string path = (dir_ / "out.gpkg").string();
  std::ofstream(path, std::ios::binary) << f.bytes;
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM steps"), "5");
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM trajectory"), "1");
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM gnss_fixes"), "1");
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM control_points"), "1");
  EXPECT_EQ(query_one(path, "SELECT count(DISTINCT session_id) FROM steps"), "1");
  EXPECT_EQ(query_one(path, "SELECT session_id FROM steps LIMIT 1"), id_);
  EXPECT_EQ(query_one(path, "SELECT srs_id FROM gpkg_geometry_columns WHERE table_name = 'steps'"),
            "4326");
  EXPECT_EQ(query_one(path, "SELECT z FROM gpkg_geometry_columns WHERE table_name = 'steps'"), "1");
  EXPECT_TRUE(std::filesystem::is_empty(scratch_)) << "the scratch directory was left behind";
}

TEST_P(ExportTest, GeoPackageInAnotherCrsDeclaresIt) {
  const ExportedFile f = run(ExportFormat::gpkg, "EPSG:2056");
  EXPECT_EQ(f.crs, "EPSG:2056");
  const std::string path = (dir_ / "out.gpkg").string();
  std::ofstream(path, std::ios::binary) << f.bytes;
  EXPECT_EQ(query_one(path, "SELECT srs_id FROM gpkg_geometry_columns WHERE table_name = 'steps'"),
            "2056");
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM steps"), "5");
}

TEST_P(ExportTest, GeoJsonHasTheStepsThenTheTrajectory) {
  const ExportedFile f = run(ExportFormat::geojson);
  EXPECT_EQ(f.content_type, "application/geo+json");
  const auto doc = nlohmann::json::parse(f.bytes);
  ASSERT_EQ(doc["features"].size(), 6u);
  for (int i = 0; i < 5; ++i) {
    const auto& s = doc["features"][static_cast<std::size_t>(i)];
    EXPECT_EQ(s["geometry"]["type"], "Point");
    EXPECT_EQ(s["properties"]["index"], i);
    EXPECT_FALSE(s["properties"].contains("distance_m")) << "a trajectory property on a step";
    EXPECT_NEAR(s["geometry"]["coordinates"][0].get<double>(), 6.56 + 1e-5 * (i + 1), 1e-7);
    EXPECT_NEAR(s["geometry"]["coordinates"][2].get<double>(), 400 + 0.1 * i, 1e-6);
  }
  const auto& line = doc["features"][5];
  EXPECT_EQ(line["geometry"]["type"], "LineString");
  EXPECT_EQ(line["geometry"]["coordinates"].size(), 6u);
  EXPECT_NEAR(line["properties"]["distance_m"].get<double>(), 3.5, 1e-9);
}

TEST_P(ExportTest, CsvInUtmMatchesProj) {
  const ExportedFile plain = run(ExportFormat::csv);
  const ExportedFile utm = run(ExportFormat::csv, "UTM");
  EXPECT_EQ(utm.crs, "EPSG:32632");  // 6.56° E
  const auto a = csv(plain.bytes), b = csv(utm.bytes);
  ASSERT_EQ(a.size(), 6u);
  ASSERT_EQ(b.size(), 6u);
  ASSERT_GE(a[0].size(), 3u);
  EXPECT_EQ(a[0][0], "X");
  EXPECT_EQ(a[0][1], "Y");
  EXPECT_EQ(a[0][2], "Z");
  const auto time_col = std::find(a[0].begin(), a[0].end(), "time") - a[0].begin();
  ASSERT_LT(static_cast<std::size_t>(time_col), a[0].size());
  EXPECT_EQ(a[1][static_cast<std::size_t>(time_col)].find("T"), 10u) << "ISO 8601 time expected";
  const geo::CrsTransform t("EPSG:32632");
  for (std::size_t i = 1; i < a.size(); ++i) {
    const geo::Xy xy = t.forward(std::stod(a[i][1]), std::stod(a[i][0]));
    EXPECT_NEAR(std::stod(b[i][0]), xy.x, 1e-3) << "row " << i;
    EXPECT_NEAR(std::stod(b[i][1]), xy.y, 1e-3) << "row " << i;
    EXPECT_EQ(std::stod(b[i][2]), std::stod(a[i][2])) << "row " << i;
  }
}

TEST_P(ExportTest, GpxHasATrackPointPerStep) {
  const ExportedFile f = run(ExportFormat::gpx);
  EXPECT_EQ(f.content_type, "application/gpx+xml");
  EXPECT_EQ(count(f.bytes, "<trk>"), 1);
  EXPECT_EQ(count(f.bytes, "<trkpt "), 5);
  EXPECT_EQ(count(f.bytes, "<ele>"), 5);
  EXPECT_EQ(count(f.bytes, "<time>"), 5);
  EXPECT_NE(f.bytes.find(id_), std::string::npos) << "the track is named after the session";
}

TEST_P(ExportTest, KmlHasTheWalkAndItsSteps) {
  const ExportedFile f = run(ExportFormat::kml);
  EXPECT_EQ(f.content_type, "application/vnd.google-earth.kml+xml");
  EXPECT_EQ(count(f.bytes, "<Placemark>"), 6);
  EXPECT_EQ(count(f.bytes, "<LineString>"), 1);
  EXPECT_NE(f.bytes.find("<name>" + id_ + "</name>"), std::string::npos);
  EXPECT_NE(f.bytes.find("3.5 m in 5 steps"), std::string::npos);
}

TEST_P(ExportTest, FlatGeobufAndShapefileZip) {
  const ExportedFile fgb = run(ExportFormat::fgb, "EPSG:3857");
  EXPECT_EQ(fgb.bytes.substr(0, 3), "fgb");
  EXPECT_EQ(fgb.content_type, "application/flatgeobuf");
  const ExportedFile shp = run(ExportFormat::shp, "EPSG:2056");
  EXPECT_EQ(shp.bytes.substr(0, 4), "PK\x03\x04");
  EXPECT_EQ(shp.file_name, id_ + ".shp.zip");
  for (const char* layer : {"steps", "trajectory", "gnss_fixes", "control_points"})
    for (const char* ext : {".shp", ".shx", ".dbf", ".prj", ".cpg"})
      EXPECT_NE(shp.bytes.find(std::string(layer) + ext), std::string::npos) << layer << ext;
  EXPECT_TRUE(std::filesystem::is_empty(scratch_));
}

TEST_P(ExportTest, RefusesWhatItCannotDo) {
  auto [status, text] = refused(ExportFormat::gpx, "EPSG:2056");
  EXPECT_EQ(status, 400);
  EXPECT_NE(text.find("gpx"), std::string::npos) << text;
  std::tie(status, text) = refused(ExportFormat::geojson, "EPSG:3857");
  EXPECT_EQ(status, 400);
  EXPECT_NE(text.find("geojson"), std::string::npos) << text;
  std::tie(status, text) = refused(ExportFormat::csv, "EPSG:999999");
  EXPECT_EQ(status, 400);
  EXPECT_NE(text.find("EPSG:999999"), std::string::npos) << text;
  std::tie(status, text) = refused(ExportFormat::shp, "/etc/hostname");  // no files read
  EXPECT_EQ(status, 400);
  std::tie(status, text) = refused(ExportFormat::csv, "EPSG:4978");  // geocentric
  EXPECT_EQ(status, 400);
  EXPECT_NO_THROW(run(ExportFormat::kml, "EPSG:4326"));
  id_ = "'; DROP TABLE steps; --";
  std::tie(status, text) = refused(ExportFormat::csv, "");
  EXPECT_EQ(status, 400);
}

TRAVERSE_ON_EVERY_STORE(ExportTest);

// The same session exported from either backend is the same file, byte for byte (its id aside,
// which each store draws at random).
TEST(ExportBackends, TheTextFormatsAreTheSameFromBothStores) {
  std::string why;
  const auto uri = traverse::testing::fresh_pg_database(&why);
  if (!uri) GTEST_SKIP() << "PostgreSQL store not tested: " << why;
  const auto dir =
      std::filesystem::temp_directory_path() / ("traverse-export-test-" + db::random_hex(12));
  std::map<ExportFormat, std::string> files[2];
  for (const int postgres : {0, 1}) {
    const std::string source = postgres ? *uri : dir.string();
    auto store = db::open_store(source);
    db::NewSession n;
    n.format = "native";
    n.device_id = "dev-1";
    n.raw = store->put_raw("a walk");
    const auto id = store->create_session(n).session.id;
    store->finish_job(*store->claim_job(), sample_result(7));
    for (const auto f :
         {ExportFormat::csv, ExportFormat::geojson, ExportFormat::gpx, ExportFormat::kml}) {
      ExportRequest q;
      q.source = postgres ? source : (dir / "traverse.gpkg").string();
      q.session_id = id;
      q.format = f;
      q.temp_root = dir.string();
      std::string bytes = export_session(q).bytes;
      for (auto p = bytes.find(id); p != std::string::npos; p = bytes.find(id))
        bytes.replace(p, id.size(), "SESSION");
      files[postgres][f] = bytes;
    }
  }
  for (const auto& [f, bytes] : files[0])
    EXPECT_EQ(bytes, files[1][f]) << export_format_name(f) << " differs between the backends";
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

}  // namespace
}  // namespace traverse::server
