// The PostGIS feature reader answers as the GeoPackage's: the same walks, written to both stores
// (finish_job), give identical FeatureRows (fids, values, coordinates), counts and errors for every
// filter kind, sorting and paging, including the edge cases of the geometry tests (a step exactly
// on a polygon's edge or vertex, inside a hole, on a hole's edge, a box's edge, the antimeridian).
// The layers are real PostGIS layers: their columns are the FeatureSchema's, their geometry
// types and SRID the ones GIS clients read, and bbox goes through the GiST index.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "db/postgres/feature_sql.hpp"
#include "db_filters.hpp"
#include "db_fixture.hpp"

namespace traverse::db {
namespace {

using Kind = Filter::Kind;
using Op = Filter::Op;
using testing::bbox;
using testing::combine;
using testing::compare;

// Steps on a grid of 1/1024 degree: every coordinate and every difference of two is exact in
// binary, so "on the edge" means on it for both backends' arithmetic.
constexpr double kCell = 1.0 / 1024;
constexpr double kLon0 = 6.5, kLat0 = 46.5;
const char* const kMotions[] = {"forward", "turning", "Forward", "side_left", "standing"};

SessionResult walk(int s) {
  SessionResult r = testing::sample_result(0);
  r.steps.clear();
  r.fixes.clear();
  r.control_points.clear();
  r.trajectory.coordinates.clear();
  const int n = 40;
  for (int i = 0; i < n; ++i) {
    StepRow st;
    st.index = i;
    st.t = 0.5 * i;
    if (!(s == 1 && i % 6 == 0)) st.time_unix = 1.7e9 + 1000.0 * s + st.t + 0.0004 * i;
    st.lon = kLon0 + kCell * ((i * 7 + s * 3) % 16);
    st.lat = kLat0 + kCell * ((i * 5 + s) % 16);
    st.alt = 400 + i;
    st.length_m = 0.6 + 0.01 * (i % 5);
    st.motion = kMotions[(i + s) % 5];
    st.azimuth_source = i == 3 ? "50%_off*x" : (i == 4 ? "50AB_offYx" : "compass");
    st.vertical_mode = i % 9 == 0 ? "Stairs" : "level";
    st.disturbed = i % 3 == 0;
    if (i % 4 != 0) st.floor = i % 2;
    r.steps.push_back(st);
    r.trajectory.coordinates.push_back({st.lon, st.lat, st.alt});
  }
  if (s == 2) {  // two steps either side of the antimeridian
    r.steps[0].lon = 179.95, r.steps[0].lat = 1;
    r.steps[1].lon = -179.95, r.steps[1].lat = -1;
    r.trajectory.coordinates.resize(2);
    r.trajectory.coordinates = {{kLon0, kLat0 + 4 * kCell, 1},
                                {kLon0 + 8 * kCell, kLat0 + 12 * kCell, 2}};
  }
  for (int k = 0; k < 4; ++k) {
    FixRow f;
    f.t = k;
    if (k != 2) f.time_unix = 1.7e9 + 1000.0 * s + k;
    f.lon = kLon0 + kCell * (k + s), f.lat = kLat0 + kCell * (2 * k);
    f.h_acc_m = 3 + k;
    f.accepted = k % 2 == 0;
    f.reason = k % 2 ? "far" : "ok";
    if (k != 1) f.innovation_m = 0.5 * k;
    r.fixes.push_back(f);
    ControlPointRow c;
    c.t = k;
    c.lon = f.lon, c.lat = f.lat + kCell;
    if (k) c.alt = 400 + k;
    c.sigma_m = 0.1 * k;
    if (k % 2) c.floor = k;
    c.name = k ? "cp" + std::to_string(k) : "";
    r.control_points.push_back(c);
  }
  r.trajectory.start_unix = 1.7e9 + 1000.0 * s;
  if (s != 1) r.trajectory.end_unix = 1.7e9 + 1000.0 * s + 20;
  r.trajectory.distance_m = 10.5 * s;
  r.trajectory.steps = n;
  return r;
}

class PgFeatureParityTest : public testing::SqliteStoreTest {
 protected:
  void SetUp() override {
    testing::SqliteStoreTest::SetUp();
    std::string why;
    const auto uri = traverse::testing::fresh_pg_database(&why);
    if (!uri) GTEST_SKIP() << "PostgreSQL store not tested: " << why;
    pg_uri_ = *uri;
    pg_store_ = open_store(pg_uri_);
    for (int s = 0; s < 3; ++s) {
      const auto r = walk(s);
      for (Store* store : {store_.get(), pg_store_.get()}) {
        NewSession n;
        n.client_id = "p" + std::to_string(s);
        n.format = "native";
        n.device_id = "dev-1";
        n.subject_id = "walker";
        n.raw = store->put_raw("parity walk " + std::to_string(s));
        const auto id = store->create_session(n).session.id;
        (store == store_.get() ? sqlite_ids_ : pg_ids_).push_back(id);
        const auto job = store->claim_job();
        ASSERT_TRUE(job);
        store->finish_job(*job, r);
      }
      same_session_[pg_ids_.back()] = sqlite_ids_.back();
    }
    pg_ = &pg_store_->features();
  }

  // The session ids are each store's own (random): the PostgreSQL rows name the GeoPackage's.
  void rename_sessions(std::vector<FeatureRow>& rows) const {
    for (auto& r : rows) {
      auto& id = std::get<std::string>(r.values[0]);
      id = same_session_.at(id);
    }
  }

  static std::vector<FeatureRow> rows(const FeatureReader& r, const FeatureQuery& q) {
    std::vector<FeatureRow> out;
    r.read_features(q, [&](const FeatureRow& row) {
      out.push_back(row);
      return true;
    });
    return out;
  }

  // The same answer from both, or the same QueryError; returns the number of rows.
  // `session`: the query's session_id is that walk's, in each store.
  std::size_t same(FeatureQuery q, const std::string& what, int session = -1) {
    std::string sqlite_error, pg_error;
    std::vector<FeatureRow> a, b;
    std::int64_t na = -1, nb = -1;
    if (session >= 0) q.session_id = sqlite_ids_[static_cast<std::size_t>(session)];
    try {
      a = rows(store_->features(), q);
      na = store_->features().count_features(q);
    } catch (const QueryError& e) {
      sqlite_error = e.what();
    }
    if (session >= 0) q.session_id = pg_ids_[static_cast<std::size_t>(session)];
    try {
      b = rows(*pg_, q);
      rename_sessions(b);
      nb = pg_->count_features(q);
    } catch (const QueryError& e) {
      pg_error = e.what();
    }
    EXPECT_EQ(pg_error, sqlite_error) << what;
    EXPECT_EQ(nb, na) << what;
    EXPECT_EQ(b.size(), a.size()) << what;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
      EXPECT_EQ(b[i].fid, a[i].fid) << what << " row " << i;
      EXPECT_EQ(b[i].values, a[i].values) << what << " fid " << a[i].fid;
      EXPECT_EQ(b[i].coordinates, a[i].coordinates) << what << " fid " << a[i].fid;
    }
    if (!sqlite_error.empty()) return 0;
    // The cursor agrees too.
    auto cursor = pg_->open_features(q);
    EXPECT_EQ(cursor->matched(), na) << what;
    std::size_t n = 0;
    while (const FeatureRow* r = cursor->next()) {
      if (n < a.size()) {
        EXPECT_EQ(r->fid, a[n].fid) << what;
      }
      ++n;
    }
    EXPECT_EQ(n, a.size()) << what;
    ++queries_;
    return a.size();
  }

  static constexpr FeatureTable kTables[] = {FeatureTable::steps, FeatureTable::trajectories,
                                             FeatureTable::gnss_fixes,
                                             FeatureTable::control_points};
  std::string pg_uri_;
  std::unique_ptr<Store> pg_store_;
  const FeatureReader* pg_ = nullptr;
  std::vector<std::string> sqlite_ids_, pg_ids_;
  std::map<std::string, std::string> same_session_;  // PostgreSQL's id → the GeoPackage's
  int queries_ = 0;
};

Filter shape(Shape::Type type, std::vector<std::vector<std::array<double, 2>>> parts) {
  Filter f;
  f.kind = Kind::intersects;
  f.shape.type = type;
  f.shape.parts = std::move(parts);
  return f;
}
double gx(int i) {
  return kLon0 + kCell * i;
}
double gy(int j) {
  return kLat0 + kCell * j;
}

TEST_F(PgFeatureParityTest, EveryFilterKindSortAndPageAnswersTheSame) {
  std::vector<std::pair<std::string, Filter>> filters = {{"all", Filter{}}};
  auto add = [&](std::string name, Filter f) {
    filters.emplace_back(std::move(name), std::move(f));
  };
  for (int op = 0; op < 6; ++op) {
    const auto o = static_cast<Op>(op);
    const std::string n = "op" + std::to_string(op);
    add(n + " index", compare("index", o, std::int64_t{10}));
    add(n + " index 10.5", compare("index", o, 10.5));
    add(n + " index '7'", compare("index", o, std::string("7")));
    add(n + " length_m", compare("length_m", o, std::string("0.62")));
    add(n + " motion", compare("motion", o, std::string("forward")));
    add(n + " motion nocase", compare("motion", o, std::string("FORWARD"), false));
    add(n + " vertical_mode nocase", compare("vertical_mode", o, std::string("stairs"), false));
    add(n + " disturbed", compare("disturbed", o, std::string("true")));
    add(n + " disturbed 0.5", compare("disturbed", o, 0.5));
    add(n + " time", compare("time", o, 1.7e9 + 1000 + 5));
    add(n + " time iso", compare("time", o, std::string("2023-11-14T22:30:05+01:00")));
    add(n + " fid", compare("fid", o, std::int64_t{50}));
    add(n + " floor", compare("floor", o, std::int64_t{1}));
    add(n + " device", compare("device_id", o, std::string("dev-1")));
  }
  Filter between = compare("t", Op::eq, 2.0);
  between.kind = Kind::between;
  between.value2 = std::string("5.5");
  add("between t", between);
  between.column = "motion", between.value = std::string("a"), between.value2 = std::string("g");
  add("between motion", between);
  between.column = "time", between.value = 1.7e9 + 3,
  between.value2 = std::string("2023-11-14T22:30:05Z");
  add("between time", between);
  for (const char* p : {"for*", "?orward", "FOR*", "50%_off\\*x", "50%_OFF\\*X", "50*off?x", "*",
                        "", "st_*", "ends in \\"})
    for (const bool mc : {true, false}) {
      Filter f = compare("azimuth_source", Op::eq, std::string(p), mc);
      f.kind = Kind::like;
      add(std::string("like ") + p + (mc ? "" : " nocase"), f);
      f.column = "motion";
      add(std::string("like motion ") + p + (mc ? "" : " nocase"), f);
    }
  Filter like_time = compare("time", Op::eq, std::string("2023-11-14T22:1*"));
  like_time.kind = Kind::like;
  add("like time", like_time);
  for (const char* c : {"floor", "time", "geom", "nope"}) {
    Filter f;
    f.kind = Kind::is_null;
    f.column = c;
    add(std::string("is_null ") + c, f);
  }
  // Boxes: inside, edges exactly on steps, a hair outside, across the antimeridian, bad ones.
  add("box", bbox(gx(2), gy(3), gx(9), gy(11)));
  add("box point", bbox(gx(7), gy(5), gx(7), gy(5)));
  add("box flat", bbox(gx(2), gy(5), gx(12), gy(5)));
  add("box thin", bbox(gx(7), gy(1), gx(7), gy(12)));
  add("box hair", bbox(gx(7) + 1e-11, gy(5) - 1e-11, gx(7) + 2e-11, gy(5) + 1e-11));
  add("box across", bbox(179.9, -5, -179.9, 5));
  add("box everything", bbox(-180, -90, 180, 90));
  add("box bad", bbox(0, 5, 1, 4));
  add("box nan", bbox(0, NAN, 1, 4));
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> cell(-1, 17);
  for (int k = 0; k < 20; ++k) {
    int a = cell(rng), b = cell(rng), c = cell(rng), d = cell(rng);
    if (a > c) std::swap(a, c);
    if (b > d) std::swap(b, d);
    add("box " + std::to_string(k), bbox(gx(a), gy(b), gx(c), gy(d)));
  }
  // Polygons: edges and vertices on steps, a hole with steps inside and on its edge, two
  // outer rings, a diagonal edge through grid points; lines; points.
  using P = Shape::Type;
  add("square",
      shape(P::polygon, {{{gx(2), gy(2)}, {gx(10), gy(2)}, {gx(10), gy(10)}, {gx(2), gy(10)}}}));
  add("square with hole",
      shape(P::polygon, {{{gx(0), gy(0)}, {gx(15), gy(0)}, {gx(15), gy(15)}, {gx(0), gy(15)}},
                         {{gx(4), gy(4)}, {gx(11), gy(4)}, {gx(11), gy(11)}, {gx(4), gy(11)}}}));
  add("two squares",
      shape(P::polygon, {{{gx(0), gy(0)}, {gx(3), gy(0)}, {gx(3), gy(3)}, {gx(0), gy(3)}},
                         {{gx(8), gy(8)}, {gx(14), gy(8)}, {gx(14), gy(14)}, {gx(8), gy(14)}}}));
  add("triangle diagonal",
      shape(P::polygon, {{{gx(0), gy(0)}, {gx(12), gy(12)}, {gx(12), gy(0)}}}));
  add("closed ring",
      shape(P::polygon, {{{gx(1), gy(1)}, {gx(6), gy(1)}, {gx(6), gy(9)}, {gx(1), gy(1)}}}));
  add("line", shape(P::line, {{{gx(0), gy(0)}, {gx(15), gy(15)}}}));
  add("polyline", shape(P::line, {{{gx(0), gy(5)}, {gx(15), gy(5)}, {gx(15), gy(9)}}}));
  add("points", shape(P::point, {{{gx(7), gy(5)}}, {{gx(3), gy(3)}}, {{gx(100), gy(0)}}}));
  add("no shape", shape(P::polygon, {}));
  add("short ring", shape(P::polygon, {{{0, 0}, {1, 1}}}));
  Filter ids;
  ids.kind = Kind::resource_id;
  add("no ids", ids);
  ids.ids = {3, 50, 987654, 120, -1};
  add("ids", ids);
  for (std::int64_t i = 1200; i > 0; i -= 3) ids.ids.push_back(i);
  add("many ids", ids);
  Filter during;
  during.kind = Kind::during;
  during.from_unix = 1.7e9 + 1000 + 3;
  during.to_unix = 1.7e9 + 2000 + 4.5;
  add("during", during);
  during.to_unix.reset();
  add("during from", during);
  during.from_unix = 1.7e9 + 2000 + 4.5, during.to_unix = 1.7e9 + 1000;
  add("during backwards", during);
  add("nested",
      combine(Kind::and_, {combine(Kind::or_, {compare("motion", Op::eq, std::string("forward")),
                                               bbox(gx(0), gy(0), gx(5), gy(5))}),
                           combine(Kind::not_, {compare("disturbed", Op::eq, std::int64_t{1})})}));
  add("empty and", combine(Kind::and_, {}));
  add("not two", combine(Kind::not_, {Filter{}, Filter{}}));
  add("geom compare", compare("geom", Op::eq, std::string("x")));
  add("index abc", compare("index", Op::eq, std::string("abc")));
  add("time yesterday", compare("time", Op::eq, std::string("yesterday")));

  std::size_t matched = 0;
  for (const auto t : kTables)
    for (const auto& [name, f] : filters) {
      FeatureQuery q;
      q.table = t;
      q.filter = f;
      matched += same(q, std::string(to_string(t)) + ": " + name);
    }
  EXPECT_GT(matched, 1000u);  // the filters select something

  // Sorting by every column both ways, with a filter, a session and pages.
  for (const auto t : kTables) {
    const auto& s = feature_schema(t);
    for (const auto& col : s.columns)
      for (const bool desc : {false, true}) {
        if (col.name == "session_id") continue;  // random ids, each store its own
        FeatureQuery q;
        q.table = t;
        q.sort = {{col.name, desc}};
        same(q, std::string(to_string(t)) + " sort " + col.name + (desc ? " desc" : ""));
        q.sort.push_back({s.columns.back().name, !desc});
        same(q, std::string(to_string(t)) + " sorted " + col.name + " in a session", 1);
        q.start_index = 5;
        q.count = 9;
        same(q, std::string(to_string(t)) + " page sorted " + col.name);
      }
  }
  FeatureQuery q;
  q.sort = {{"fid", true}, {"motion", false}};
  same(q, "fid desc");
  q.sort = {{"nope", false}};
  same(q, "sort nope");
  q.sort = {{"geom", false}};
  same(q, "sort geom");
  q.sort = {{"motion", true}};
  q.filter = bbox(gx(2), gy(3), gx(14), gy(11));
  for (q.start_index = 0; q.start_index < 45; q.start_index += 7) {
    q.count = 7;
    same(q, "paged at " + std::to_string(q.start_index), 1);
  }
  q.count = 0;
  same(q, "count 0", 1);
  q.count = -2;
  same(q, "count -2");
  q.count = 5, q.start_index = -1;
  same(q, "start -1");
  same(FeatureQuery{}, "a session", 2);
  FeatureQuery none;
  none.session_id = "no-such-session";
  same(none, "no such session");
  EXPECT_GT(queries_, 400);
}

TEST_F(PgFeatureParityTest, ExtentsAndFeaturesByFid) {
  for (const auto t : kTables) {
    EXPECT_EQ(pg_->time_extent(t), store_->features().time_extent(t)) << to_string(t);
    EXPECT_EQ(pg_->extent(t), store_->features().extent(t)) << to_string(t);
    for (const std::int64_t fid : {1, 2, 40, 41, 999}) {
      auto a = pg_->feature(t, fid);
      const auto b = store_->features().feature(t, fid);
      ASSERT_EQ(a.has_value(), b.has_value()) << to_string(t) << " " << fid;
      if (!a) continue;
      std::vector<FeatureRow> one{*a};
      rename_sessions(one);
      EXPECT_EQ(one[0].values, b->values);
      EXPECT_EQ(one[0].coordinates, b->coordinates);
    }
  }
}

// The layers as GIS clients see them: geometry_columns gives PointZ, LineStringZ and Point in
// EPSG:4326, the columns are the FeatureSchema's, and a bbox query uses the GiST index.
TEST_F(PgFeatureParityTest, LayersAreProperPostgisLayers) {
  pg::Connection conn(pg_uri_);
  auto* c = &conn;
  const std::pair<FeatureTable, const char*> kinds[] = {
      {FeatureTable::steps, "POINT:3"},
      {FeatureTable::trajectories, "LINESTRING:3"},
      {FeatureTable::gnss_fixes, "POINT:2"},
      {FeatureTable::control_points, "POINT:2"}};
  for (const auto& [t, kind] : kinds) {
    const auto g = c->exec(
        "SELECT type || ':' || coord_dimension || ':' || srid FROM geometry_columns "
        "WHERE f_table_name = $1 AND f_geometry_column = 'geom'",
        pg::Params().add(to_string(t)));
    ASSERT_EQ(g.rows(), 1) << to_string(t);
    EXPECT_EQ(g.text(0, 0), std::string(kind) + ":4326");
    const auto cols = c->exec(
        "SELECT column_name FROM information_schema.columns WHERE table_name = $1 "
        "AND column_name NOT IN ('fid', 'geom') ORDER BY ordinal_position",
        pg::Params().add(to_string(t)));
    const auto& s = feature_schema(t);
    ASSERT_EQ(cols.rows(), static_cast<int>(s.columns.size())) << to_string(t);
    for (int i = 0; i < cols.rows(); ++i)
      EXPECT_EQ(cols.text(i, 0), s.columns[static_cast<std::size_t>(i)].name);
  }
  // The planner's choice on a table this small is a sequential scan; with those off, the GiST
  // index must serve the box (it could not if the SQL hid `geom &&` from it).
  c->exec("ANALYZE steps");
  pg::Transaction tx(*c);
  c->exec("SET LOCAL enable_seqscan = off");
  FeatureQuery q;
  q.filter = bbox(gx(2), gy(3), gx(9), gy(11));
  q.count = 10;
  const auto sql = pg::feature_select_sql(q);
  pg::Params p;
  for (const auto& a : sql.args) std::visit([&](const auto& v) { p.add(v); }, a);
  const auto plan = c->exec("EXPLAIN " + sql.sql, p);
  std::string text;
  for (int i = 0; i < plan.rows(); ++i) text += plan.text(i, 0) + "\n";
  EXPECT_NE(text.find("steps_geom"), std::string::npos) << text;
}

// ogrinfo (GDAL) opens the layers directly, as QGIS does.
TEST_F(PgFeatureParityTest, OgrinfoOpensTheLayers) {
  if (std::system("command -v ogrinfo >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "ogrinfo is not installed (Debian: gdal-bin)";
  const std::string uri = pg_uri_;
  const auto out = (dir_ / "ogrinfo.txt").string();
  const std::string cmd = "ogrinfo -ro -so 'PG:" + uri + "' > " + out + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::slurp(out);
  const auto listing = testing::slurp(out);
  for (const char* layer : {"steps (3D Point)", "trajectories (3D Line String)",
                            "gnss_fixes (Point)", "control_points (Point)"})
    EXPECT_NE(listing.find(layer), std::string::npos) << layer << "\n" << listing;
  const std::string one = "ogrinfo -ro -so 'PG:" + uri + "' steps > " + out + " 2>&1";
  ASSERT_EQ(std::system(one.c_str()), 0);
  const auto steps = testing::slurp(out);
  EXPECT_NE(steps.find("Feature Count: 120"), std::string::npos) << steps;
  EXPECT_NE(steps.find("EPSG\",4326"), std::string::npos) << steps;
}

}  // namespace
}  // namespace traverse::db
