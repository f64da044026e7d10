// The PostGIS feature reader answers as the GeoPackage's: the same rows, written to both, give
// identical FeatureRows (fids, values, coordinates), counts and errors for every filter kind,
// sorting and paging, including the edge cases of the geometry tests (a step exactly on a
// polygon's edge or vertex, inside a hole, on a hole's edge, a box's edge, the antimeridian).
// The layers are real PostGIS layers: their columns are the FeatureSchema's, their geometry
// types and SRID the ones GIS clients read, and bbox goes through the GiST index.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "db/feature_sql_writer.hpp"
#include "db/postgres/feature_reader.hpp"
#include "db/postgres/feature_sql.hpp"
#include "db/postgres/schema.hpp"
#include "db_fixture.hpp"

namespace traverse::db {
namespace {

using Kind = Filter::Kind;
using Op = Filter::Op;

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

// EWKT of a feature's coordinates, for the table's geometry type.
std::string ewkt(GeometryKind kind, const std::vector<std::array<double, 3>>& c) {
  std::string s = "SRID=4326;";
  s += kind == GeometryKind::point     ? "POINT ("
       : kind == GeometryKind::point_z ? "POINT Z ("
                                       : "LINESTRING Z (";
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (i) s += ", ";
    s += number_text(c[i][0]) + " " + number_text(c[i][1]);
    if (kind != GeometryKind::point) s += " " + number_text(c[i][2]);
  }
  return s + ")";
}

class PgFeatureParityTest : public testing::SqliteStoreTest {
 protected:
  void SetUp() override {
    testing::SqliteStoreTest::SetUp();
    std::string why;
    const auto uri = traverse::testing::fresh_pg_database(&why);
    if (!uri) GTEST_SKIP() << "PostgreSQL store not tested: " << why;
    pool_ = std::make_unique<pg::Pool>(*uri, 8);
    {
      auto c = pool_->acquire();
      pg::apply_migrations(*c);
    }
    pg_ = std::make_unique<PgFeatureReader>(*pool_);
    for (int s = 0; s < 3; ++s) {
      upload("parity walk " + std::to_string(s), "p" + std::to_string(s));
      const auto job = store_->claim_job();
      ASSERT_TRUE(job);
      store_->finish_job(*job, walk(s));
    }
    copy_to_postgres();
  }

  // Every row the GeoPackage holds, as its reader gives it, written into the PostGIS layers
  // with the same fids (and their sessions, for the foreign keys).
  void copy_to_postgres() {
    auto c = pool_->acquire();
    pg::Transaction tx(*c);
    std::set<std::string> sessions;
    for (const auto t : kTables) {
      const auto& s = feature_schema(t);
      std::string cols = "fid, geom", values = "$1, $2::geometry";
      for (std::size_t i = 0; i < s.columns.size(); ++i) {
        const auto& col = s.columns[i];
        cols += ", " + quoted_name(col.name);
        values += ", $" + std::to_string(i + 3) +
                  (col.type == FeatureColumn::Type::boolean ? "::integer::boolean" : "");
      }
      const std::string insert =
          "INSERT INTO " + quoted_name(to_string(t)) + " (" + cols + ") VALUES (" + values + ")";
      FeatureQuery all;
      all.table = t;
      store_->features().read_features(all, [&](const FeatureRow& r) {
        pg::Params p;
        p.add(r.fid);
        if (r.coordinates.empty())
          p.add(nullptr);
        else
          p.add(ewkt(s.geometry, r.coordinates));
        for (const auto& v : r.values) {
          if (std::holds_alternative<std::monostate>(v))
            p.add(nullptr);
          else
            std::visit(
                [&](const auto& x) {
                  if constexpr (!std::is_same_v<std::decay_t<decltype(x)>, std::monostate>)
                    p.add(x);
                },
                v);
        }
        const auto& session = std::get<std::string>(r.values[0]);
        if (sessions.insert(session).second) {
          const std::string sha(64, 'a' + static_cast<char>(sessions.size()));
          c->exec("INSERT INTO raw_uploads (sha256, bytes, data) VALUES ($1, 1, 'x')",
                  pg::Params().add(sha));
          c->exec(
              "INSERT INTO sessions (id, format, raw_sha256, raw_bytes, status, created_at, "
              "updated_at) VALUES ($1, 'native', $2, 1, 'done', now(), now())",
              pg::Params().add(session).add(sha));
        }
        c->exec(insert, p);
        ++copied_;
        return true;
      });
    }
    pg::bump_generation(*c);
    tx.commit();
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
  std::size_t same(const FeatureQuery& q, const std::string& what) {
    std::string sqlite_error, pg_error;
    std::vector<FeatureRow> a, b;
    std::int64_t na = -1, nb = -1;
    try {
      a = rows(store_->features(), q);
      na = store_->features().count_features(q);
    } catch (const QueryError& e) {
      sqlite_error = e.what();
    }
    try {
      b = rows(*pg_, q);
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
  std::unique_ptr<pg::Pool> pool_;
  std::unique_ptr<PgFeatureReader> pg_;
  int copied_ = 0, queries_ = 0;
};

Filter compare(std::string column, Op op, FeatureValue v, bool match_case = true) {
  Filter f;
  f.kind = Kind::compare;
  f.column = std::move(column);
  f.op = op;
  f.value = std::move(v);
  f.match_case = match_case;
  return f;
}
Filter of(Kind k, std::vector<Filter> children) {
  Filter f;
  f.kind = k;
  f.children = std::move(children);
  return f;
}
Filter box(double a, double b, double c, double d) {
  Filter f;
  f.kind = Kind::bbox;
  f.bbox = {a, b, c, d};
  return f;
}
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
  ASSERT_EQ(copied_, 3 * (40 + 1 + 4 + 4));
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
    add(n + " session", compare("session_id", o, std::string("m")));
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
  add("box", box(gx(2), gy(3), gx(9), gy(11)));
  add("box point", box(gx(7), gy(5), gx(7), gy(5)));
  add("box hair", box(gx(7) + 1e-11, gy(5) - 1e-11, gx(7) + 2e-11, gy(5) + 1e-11));
  add("box across", box(179.9, -5, -179.9, 5));
  add("box everything", box(-180, -90, 180, 90));
  add("box bad", box(0, 5, 1, 4));
  add("box nan", box(0, NAN, 1, 4));
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> cell(-1, 17);
  for (int k = 0; k < 20; ++k) {
    int a = cell(rng), b = cell(rng), c = cell(rng), d = cell(rng);
    if (a > c) std::swap(a, c);
    if (b > d) std::swap(b, d);
    add("box " + std::to_string(k), box(gx(a), gy(b), gx(c), gy(d)));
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
  add("nested", of(Kind::and_, {of(Kind::or_, {compare("motion", Op::eq, std::string("forward")),
                                               box(gx(0), gy(0), gx(5), gy(5))}),
                                of(Kind::not_, {compare("disturbed", Op::eq, std::int64_t{1})})}));
  add("empty and", of(Kind::and_, {}));
  add("not two", of(Kind::not_, {Filter{}, Filter{}}));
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
        FeatureQuery q;
        q.table = t;
        q.sort = {{col.name, desc}};
        same(q, std::string(to_string(t)) + " sort " + col.name + (desc ? " desc" : ""));
        q.sort.push_back({s.columns.back().name, !desc});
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
  q.filter = box(gx(2), gy(3), gx(14), gy(11));
  q.session_id = std::get<std::string>(rows(*pg_, FeatureQuery{})[50].values[0]);
  for (q.start_index = 0; q.start_index < 45; q.start_index += 7) {
    q.count = 7;
    same(q, "paged at " + std::to_string(q.start_index));
  }
  q.count = 0;
  same(q, "count 0");
  q.count = -2;
  same(q, "count -2");
  q.count = 5, q.start_index = -1;
  same(q, "start -1");
  EXPECT_GT(queries_, 400);
}

TEST_F(PgFeatureParityTest, ExtentsAndFeaturesByFid) {
  for (const auto t : kTables) {
    EXPECT_EQ(pg_->time_extent(t), store_->features().time_extent(t)) << to_string(t);
    for (const std::int64_t fid : {1, 2, 40, 41, 999})
      EXPECT_EQ(pg_->feature(t, fid).has_value(), store_->features().feature(t, fid).has_value());
  }
  const auto a = pg_->feature(FeatureTable::trajectories, 3),
             b = store_->features().feature(FeatureTable::trajectories, 3);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->coordinates, b->coordinates);
  EXPECT_EQ(a->values, b->values);
  // extent() reads session_extents, which the store's writer keeps; none were written here.
  EXPECT_FALSE(pg_->extent(FeatureTable::steps));
}

// The layers as GIS clients see them: geometry_columns gives PointZ, LineStringZ and Point in
// EPSG:4326, the columns are the FeatureSchema's, and a bbox query uses the GiST index.
TEST_F(PgFeatureParityTest, LayersAreProperPostgisLayers) {
  auto c = pool_->acquire();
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
  q.filter = box(gx(2), gy(3), gx(9), gy(11));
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
  auto c = pool_->acquire();
  const std::string uri = pool_->conninfo();
  const auto out = (dir_ / "ogrinfo.txt").string();
  const std::string cmd = "ogrinfo -ro -so 'PG:" + uri + "' > " + out + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::slurp(out);
  const auto listing = testing::slurp(out);
  for (const char* layer : {"steps (3D Point)", "trajectories (3D Line String)", "gnss_fixes (Point)",
                            "control_points (Point)"})
    EXPECT_NE(listing.find(layer), std::string::npos) << layer << "\n" << listing;
  const std::string one = "ogrinfo -ro -so 'PG:" + uri + "' steps > " + out + " 2>&1";
  ASSERT_EQ(std::system(one.c_str()), 0);
  const auto steps = testing::slurp(out);
  EXPECT_NE(steps.find("Feature Count: 120"), std::string::npos) << steps;
  EXPECT_NE(steps.find("EPSG\",4326"), std::string::npos) << steps;
}

}  // namespace
}  // namespace traverse::db
