// The file is a valid GeoPackage that GDAL (and so QGIS) reads with the right layers.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>

#include "db_fixture.hpp"

namespace traverse::db::testing {
namespace {

using GeoPackageTest = SqliteStoreTest;

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p)) out += buf.data();
  pclose(p);
  return out;
}

bool have_ogrinfo() {
  return std::system("command -v ogrinfo > /dev/null 2>&1") == 0;
}

Job finish_one(Store& store, const SessionResult& r) {
  auto job = store.claim_job();
  EXPECT_TRUE(job);
  if (!job) return {};
  store.finish_job(*job, r);
  return *job;
}

TEST_F(GeoPackageTest, HeaderAndCoreTables) {
  EXPECT_EQ(query_one(gpkg(), "PRAGMA application_id"), std::to_string(0x47504B47));
  EXPECT_EQ(query_one(gpkg(), "PRAGMA user_version"), "10300");
  EXPECT_EQ(query_one(gpkg(), "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(query(gpkg(), "SELECT srs_id FROM gpkg_spatial_ref_sys ORDER BY srs_id"),
            (std::vector<std::string>{"-1", "0", "4326"}));
  EXPECT_EQ(query(gpkg(),
                  "SELECT table_name || ':' || geometry_type_name || ':' || z "
                  "FROM gpkg_geometry_columns ORDER BY table_name"),
            (std::vector<std::string>{"control_points:POINT:0", "gnss_fixes:POINT:0",
                                      "steps:POINT:1", "trajectories:LINESTRING:1"}));
  EXPECT_EQ(query_one(gpkg(),
                      "SELECT count(*) FROM gpkg_extensions WHERE "
                      "extension_name = 'gpkg_rtree_index' AND column_name = 'geom'"),
            "4");
  for (const char* t : {"sessions", "jobs", "devices", "subjects", "tokens", "push_messages"})
    EXPECT_EQ(query_one(gpkg(), std::string("SELECT data_type FROM gpkg_contents WHERE "
                                            "table_name = '") +
                                    t + "'"),
              "attributes")
        << t;
  EXPECT_EQ(query_one(gpkg(), "PRAGMA foreign_key_check"), "<no row>");
}

TEST_F(GeoPackageTest, IntegrityCheckAfterWrites) {
  upload("one");
  upload("two");
  finish_one(*store_, sample_result(20));
  finish_one(*store_, sample_result(5));
  store_.reset();
  EXPECT_EQ(query_one(gpkg(), "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(query_one(gpkg(), "PRAGMA foreign_key_check"), "<no row>");
}

TEST_F(GeoPackageTest, RtreeFollowsInsertsReplacementsAndDeletes) {
  const auto id = upload("walk").session.id;
  const auto job = finish_one(*store_, sample_result(10));
  EXPECT_EQ(query_one(gpkg(), "SELECT count(*) FROM rtree_steps_geom"), "10");
  EXPECT_EQ(query_one(gpkg(), "SELECT count(*) FROM rtree_trajectories_geom"), "1");
  EXPECT_EQ(query_one(gpkg(), "SELECT count(*) FROM rtree_gnss_fixes_geom"), "1");
  EXPECT_EQ(query_one(gpkg(), "SELECT count(*) FROM rtree_control_points_geom"), "1");
  // Every entry is the box of its own feature (R-tree boxes are float, hence the tolerance).
  EXPECT_EQ(query_one(gpkg(),
                      "SELECT count(*) FROM steps s JOIN rtree_steps_geom r ON r.id = s.fid "
                      "WHERE abs(r.minx - (6.56 + 1e-5 * (s.\"index\" + 1))) < 1e-4 "
                      "AND abs(r.maxy - (46.52 + 1e-5 * (s.\"index\" + 1))) < 1e-4"),
            "10");
  // A bbox search through the index finds the walk and nothing far away.
  EXPECT_EQ(query_one(gpkg(),
                      "SELECT count(*) FROM rtree_steps_geom WHERE "
                      "maxx >= 6.5 AND minx <= 6.6 AND maxy >= 46.5 AND miny <= 46.6"),
            "10");
  EXPECT_EQ(query_one(gpkg(), "SELECT count(*) FROM rtree_steps_geom WHERE minx > 10"), "0");

  ASSERT_TRUE(store_->reprocess(id, "{}"));
  finish_one(*store_, sample_result(4, 8.0, 47.0));
  EXPECT_EQ(query_one(gpkg(), "SELECT count(*) FROM rtree_steps_geom"), "4");
  EXPECT_EQ(query_one(gpkg(), "SELECT count(*) FROM rtree_steps_geom WHERE minx < 7"), "0");
  // The extent followed the replacement (recomputed, not only widened).
  EXPECT_GT(
      std::stod(query_one(gpkg(), "SELECT min_x FROM gpkg_contents WHERE table_name = 'steps'")),
      7.9);

  ASSERT_TRUE(store_->delete_session(id));
  for (const char* t : {"steps", "trajectories", "gnss_fixes", "control_points"})
    EXPECT_EQ(query_one(gpkg(), std::string("SELECT count(*) FROM rtree_") + t + "_geom"), "0")
        << t;
  (void)job;
}

TEST_F(GeoPackageTest, ContentsExtentAndLastChange) {
  EXPECT_EQ(query_one(gpkg(), "SELECT min_x FROM gpkg_contents WHERE table_name = 'steps'"),
            "NULL");
  upload("a");
  upload("b");
  finish_one(*store_, sample_result(3, 6.0, 46.0));
  finish_one(*store_, sample_result(3, 7.0, 47.0));
  const auto row = query(gpkg(),
                         "SELECT printf('%.5f %.5f %.5f %.5f', min_x, min_y, max_x, max_y) "
                         "FROM gpkg_contents WHERE table_name = 'steps'");
  ASSERT_EQ(row.size(), 1u);
  EXPECT_EQ(row[0], "6.00001 46.00001 7.00003 47.00003");
  const auto changed =
      query_one(gpkg(), "SELECT last_change FROM gpkg_contents WHERE table_name = 'steps'");
  EXPECT_EQ(changed.size(), 24u) << changed;  // 2024-05-01T12:34:56.789Z
  EXPECT_EQ(changed.back(), 'Z');
}

TEST_F(GeoPackageTest, OgrinfoListsTheFourLayers) {
  if (!have_ogrinfo()) GTEST_SKIP() << "ogrinfo (gdal-bin) not installed";
  upload("walk");
  finish_one(*store_, sample_result(12));
  store_.reset();  // checkpoint the WAL; GDAL opens the file as any client would
  const auto out = run("ogrinfo -ro -so -al '" + gpkg() + "' 2>&1");
  auto layer = [&](const std::string& name) {
    const auto at = out.find("Layer name: " + name + "\n");
    if (at == std::string::npos) return std::string();
    return out.substr(at, out.find("Layer name:", at + 1) - at);
  };
  const auto steps = layer("steps"), traj = layer("trajectories");
  const auto fixes = layer("gnss_fixes"), cps = layer("control_points");
  ASSERT_FALSE(steps.empty()) << out;
  EXPECT_NE(steps.find("Geometry: 3D Point"), std::string::npos) << steps;
  EXPECT_NE(steps.find("Feature Count: 12"), std::string::npos) << steps;
  EXPECT_NE(steps.find("disturbed: Integer(Boolean)"), std::string::npos) << steps;
  EXPECT_NE(steps.find("time: DateTime"), std::string::npos) << steps;
  EXPECT_NE(steps.find("4326"), std::string::npos) << steps;
  ASSERT_FALSE(traj.empty()) << out;
  EXPECT_NE(traj.find("Geometry: 3D Line String"), std::string::npos) << traj;
  EXPECT_NE(traj.find("Feature Count: 1"), std::string::npos) << traj;
  ASSERT_FALSE(fixes.empty()) << out;
  EXPECT_NE(fixes.find("Geometry: Point"), std::string::npos) << fixes;
  EXPECT_NE(fixes.find("Feature Count: 1"), std::string::npos) << fixes;
  ASSERT_FALSE(cps.empty()) << out;
  EXPECT_NE(cps.find("Geometry: Point"), std::string::npos) << cps;
  EXPECT_EQ(out.find("ERROR"), std::string::npos) << out;
  EXPECT_EQ(out.find("Warning"), std::string::npos) << out;

  // GDAL decodes the geometries and the attributes.
  const auto first = run("ogrinfo -ro -q '" + gpkg() +
                         "' -sql \"SELECT * FROM steps WHERE "
                         "\\\"index\\\" = 0\" 2>&1");
  EXPECT_NE(first.find("POINT Z (6.56001 46.52001 400)"), std::string::npos) << first;
  EXPECT_NE(first.find("azimuth_source (String) = compass"), std::string::npos) << first;
  EXPECT_NE(first.find("time (DateTime) = 2023/11/14 22:13:20"), std::string::npos) << first;
}

TEST_F(GeoPackageTest, GdalValidatorAcceptsTheFile) {
  const std::string script = "/usr/lib/python3/dist-packages/osgeo_utils/samples/validate_gpkg.py";
  if (!std::filesystem::exists(script) || std::system("command -v python3 > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "GDAL's validate_gpkg.py (python3-gdal) not installed";
  upload("walk");
  finish_one(*store_, sample_result(6));
  store_.reset();
  const auto out =
      run("python3 " + script + " -k --extra --warning-as-error '" + gpkg() + "' 2>&1; echo rc=$?");
  EXPECT_NE(out.find("rc=0"), std::string::npos) << out;
}

}  // namespace
}  // namespace traverse::db::testing
