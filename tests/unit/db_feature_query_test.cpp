// The feature reader on a real GeoPackage: every filter kind against a brute-force evaluation of
// the same rows, sorting, paging, the schema against the file, errors and injection attempts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <thread>

#include "db/gpkg_geometry.hpp"
#include "db/iso_time.hpp"
#include "db_filters.hpp"
#include "db_fixture.hpp"

namespace traverse::db {
namespace {

using testing::bbox;
using testing::combine;
using testing::compare;
using testing::during;
using testing::like;
using testing::query;
using testing::StoreTest;
using Kind = Filter::Kind;

// What the test wrote, to evaluate filters on by hand.
struct Written {
  std::string session_id;
  StepRow step;
  std::int64_t fid = 0;
};

const char* const kMotions[] = {"forward", "turning", "Forward", "side_left", "standing"};

class FeatureQueryTest : public StoreTest {
 protected:
  void SetUp() override {
    StoreTest::SetUp();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    for (int s = 0; s < 3; ++s) {
      SessionResult r = testing::sample_result(0);
      r.steps.clear();
      const int n = s == 0 ? 40 : 25;
      for (int i = 0; i < n; ++i) {
        StepRow st;
        st.index = i;
        st.t = 0.5 * i;
        if (!(s == 1 && i % 6 == 0)) st.time_unix = 1.7e9 + 1000.0 * s + st.t;
        st.lon = 6.5 + 0.01 * u(rng);
        st.lat = 46.5 + 0.01 * u(rng);
        st.alt = 400 + i;
        st.length_m = 0.6 + 0.01 * (i % 5);
        st.motion = kMotions[(i + s) % 5];
        st.azimuth_source = i == 3 ? "50%_off*x" : (i == 4 ? "50AB_offYx" : "compass");
        st.vertical_mode = "level";
        st.disturbed = i % 3 == 0;
        if (i % 4 != 0) st.floor = i % 2;
        r.steps.push_back(st);
      }
      if (s == 2) {  // two steps either side of the antimeridian
        r.steps[0].lon = 179.95, r.steps[0].lat = 1;
        r.steps[1].lon = -179.95, r.steps[1].lat = -1;
      }
      const auto id = write_session(r, "s" + std::to_string(s));
      for (const auto& st : r.steps) written_.push_back({id, st, 0});
      sessions_.push_back(id);
    }
    // fids follow insertion order.
    std::vector<std::int64_t> fids;
    FeatureQuery all;
    reader().read_features(all, [&](const FeatureRow& row) {
      fids.push_back(row.fid);
      return true;
    });
    ASSERT_EQ(fids.size(), written_.size());
    for (std::size_t i = 0; i < fids.size(); ++i) written_[i].fid = fids[i];
  }

  std::string write_session(const SessionResult& r, const std::string& name) {
    const auto created = upload("bytes of " + name, name).session;
    const auto job = store_->claim_job();
    EXPECT_TRUE(job);
    store_->finish_job(*job, r);
    return created.id;
  }

  const FeatureReader& reader() const { return store_->features(); }

  std::vector<std::int64_t> fids(const FeatureQuery& q) const {
    std::vector<std::int64_t> out;
    reader().read_features(q, [&](const FeatureRow& row) {
      out.push_back(row.fid);
      return true;
    });
    return out;
  }
  std::vector<std::int64_t> fids(const Filter& f, const std::string& session = "") const {
    FeatureQuery q;
    q.filter = f;
    q.session_id = session;
    const auto out = fids(q);
    EXPECT_EQ(reader().count_features(q), static_cast<std::int64_t>(out.size()));
    return out;
  }
  template <typename Pred>
  std::vector<std::int64_t> expected(Pred p) const {
    std::vector<std::int64_t> out;
    for (const auto& w : written_)
      if (p(w)) out.push_back(w.fid);
    return out;
  }

  std::vector<Written> written_;
  std::vector<std::string> sessions_;
};

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// --- schema ---------------------------------------------------------------------------------

TEST_P(FeatureQueryTest, SchemaMatchesTheColumnsOfTheFile) {
  if (postgres())
    GTEST_SKIP() << "the GeoPackage file's columns; the PostGIS layers' are checked by "
                    "PgFeatureParityTest.LayersAreProperPostgisLayers";
  for (const auto t : {FeatureTable::steps, FeatureTable::trajectories, FeatureTable::gnss_fixes,
                       FeatureTable::control_points}) {
    const auto& s = feature_schema(t);
    EXPECT_EQ(s.table, t);
    EXPECT_EQ(feature_table_from(to_string(t)), t);
    const auto cols = query(gpkg(),
                            "SELECT name || ':' || type || ':' || \"notnull\" FROM "
                            "pragma_table_info('" +
                                std::string(to_string(t)) + "')");
    ASSERT_EQ(cols.size(), s.columns.size() + 2) << to_string(t);
    EXPECT_EQ(cols[0], "fid:INTEGER:1");
    EXPECT_EQ(cols[1].substr(0, 5), "geom:");
    static const char* kSql[] = {"INTEGER", "REAL", "TEXT", "BOOLEAN", "DATETIME"};
    for (std::size_t i = 0; i < s.columns.size(); ++i) {
      const auto& c = s.columns[i];
      EXPECT_EQ(cols[i + 2],
                c.name + ":" + kSql[static_cast<int>(c.type)] + ":" + (c.nullable ? "0" : "1"));
    }
    const auto geom = query(gpkg(),
                            "SELECT geometry_type_name || z FROM gpkg_geometry_columns "
                            "WHERE table_name = '" +
                                std::string(to_string(t)) + "'");
    ASSERT_EQ(geom.size(), 1u);
    const char* kind = s.geometry == GeometryKind::point     ? "POINT0"
                       : s.geometry == GeometryKind::point_z ? "POINT1"
                                                             : "LINESTRING1";
    EXPECT_EQ(geom[0], kind) << to_string(t);
    if (!s.time_column.empty()) {
      const auto it = std::find_if(s.columns.begin(), s.columns.end(),
                                   [&](const FeatureColumn& c) { return c.name == s.time_column; });
      ASSERT_NE(it, s.columns.end());
      EXPECT_EQ(it->type, FeatureColumn::Type::datetime);
    }
  }
  EXPECT_FALSE(feature_table_from("sessions"));
  EXPECT_EQ(feature_schema(FeatureTable::trajectories).time_column, "start_time");
}

// --- rows -----------------------------------------------------------------------------------

TEST_P(FeatureQueryTest, RowsCarryTypedValuesAndCoordinatesInFidOrder) {
  FeatureQuery q;
  std::vector<FeatureRow> rows;
  reader().read_features(q, [&](const FeatureRow& r) {
    rows.push_back(r);
    return true;
  });
  ASSERT_EQ(rows.size(), written_.size());
  const auto& s = feature_schema(FeatureTable::steps);
  auto at = [&](const std::string& name) {
    for (std::size_t i = 0; i < s.columns.size(); ++i)
      if (s.columns[i].name == name) return i;
    ADD_FAILURE() << name;
    return std::size_t{0};
  };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const auto& w = written_[i];
    if (i) {
      EXPECT_LT(rows[i - 1].fid, r.fid);
    }
    ASSERT_EQ(r.values.size(), s.columns.size());
    EXPECT_EQ(std::get<std::string>(r.values[at("session_id")]), w.session_id);
    EXPECT_EQ(std::get<std::int64_t>(r.values[at("index")]), w.step.index);
    EXPECT_DOUBLE_EQ(std::get<double>(r.values[at("t")]), w.step.t);
    EXPECT_EQ(std::get<std::int64_t>(r.values[at("disturbed")]), w.step.disturbed ? 1 : 0);
    EXPECT_EQ(std::get<std::string>(r.values[at("motion")]), w.step.motion);
    if (w.step.time_unix)
      EXPECT_EQ(std::get<std::string>(r.values[at("time")]), iso_utc(*w.step.time_unix));
    else
      EXPECT_TRUE(std::holds_alternative<std::monostate>(r.values[at("time")]));
    if (w.step.floor)
      EXPECT_EQ(std::get<std::int64_t>(r.values[at("floor")]), *w.step.floor);
    else
      EXPECT_TRUE(std::holds_alternative<std::monostate>(r.values[at("floor")]));
    // length_m is REAL even when the value is integral
    EXPECT_TRUE(std::holds_alternative<double>(r.values[at("length_m")]));
    ASSERT_EQ(r.coordinates.size(), 1u);
    EXPECT_DOUBLE_EQ(r.coordinates[0][0], w.step.lon);
    EXPECT_DOUBLE_EQ(r.coordinates[0][1], w.step.lat);
    EXPECT_DOUBLE_EQ(r.coordinates[0][2], w.step.alt);
  }
}

TEST_P(FeatureQueryTest, OtherTablesDecodeTheirGeometries) {
  FeatureQuery q;
  q.table = FeatureTable::trajectories;
  std::vector<FeatureRow> rows;
  reader().read_features(q, [&](const FeatureRow& r) {
    rows.push_back(r);
    return true;
  });
  ASSERT_EQ(rows.size(), 3u);
  // sample_result(0) has only the start point: no line, a NULL geometry, no coordinates.
  EXPECT_TRUE(rows[0].coordinates.empty());
  Filter no_geom;
  no_geom.kind = Kind::is_null;
  no_geom.column = "geom";
  q.filter = no_geom;
  EXPECT_EQ(reader().count_features(q), 3);
  q.filter = Filter{};
  q.table = FeatureTable::gnss_fixes;
  rows.clear();
  reader().read_features(q, [&](const FeatureRow& r) {
    rows.push_back(r);
    return true;
  });
  ASSERT_EQ(rows.size(), 3u);
  ASSERT_EQ(rows[0].coordinates.size(), 1u);
  EXPECT_DOUBLE_EQ(rows[0].coordinates[0][2], 0.0);  // 2-D point: z = 0
  EXPECT_DOUBLE_EQ(rows[0].coordinates[0][0], 6.56 + 2e-5);
}

TEST_P(FeatureQueryTest, TrajectoryLineComesBackWhole) {
  const auto id = write_session(testing::sample_result(12, 7.0, 47.0), "line");
  FeatureQuery q;
  q.table = FeatureTable::trajectories;
  q.session_id = id;
  std::vector<FeatureRow> rows;
  reader().read_features(q, [&](const FeatureRow& r) {
    rows.push_back(r);
    return true;
  });
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_EQ(rows[0].coordinates.size(), 13u);
  EXPECT_DOUBLE_EQ(rows[0].coordinates[12][0], 7.0 + 12e-5);
  EXPECT_DOUBLE_EQ(rows[0].coordinates[12][2], 400 + 1.1);
  const auto one = reader().feature(FeatureTable::trajectories, rows[0].fid);
  ASSERT_TRUE(one);
  EXPECT_EQ(one->coordinates, rows[0].coordinates);
  EXPECT_EQ(one->values, rows[0].values);
}

TEST_P(FeatureQueryTest, FeatureByFid) {
  const auto& w = written_[17];
  const auto r = reader().feature(FeatureTable::steps, w.fid);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->fid, w.fid);
  EXPECT_DOUBLE_EQ(r->coordinates.at(0)[0], w.step.lon);
  EXPECT_FALSE(reader().feature(FeatureTable::steps, 999999));
  EXPECT_FALSE(reader().feature(FeatureTable::steps, -1));
}

TEST_P(FeatureQueryTest, VisitorStopsTheStream) {
  int seen = 0;
  reader().read_features(FeatureQuery{}, [&](const FeatureRow&) { return ++seen < 3; });
  EXPECT_EQ(seen, 3);
}

TEST_P(FeatureQueryTest, CursorGivesThePageAndItsCount) {
  FeatureQuery q;
  q.filter = compare("motion", Filter::Op::eq, std::string("forward"));
  const auto want = expected([](const Written& w) { return w.step.motion == "forward"; });
  q.start_index = 2;
  q.count = 5;
  auto cursor = reader().open_features(q);
  EXPECT_EQ(cursor->matched(), static_cast<std::int64_t>(want.size()));
  std::vector<std::int64_t> got;
  while (const FeatureRow* r = cursor->next()) got.push_back(r->fid);
  EXPECT_EQ(got, std::vector<std::int64_t>(want.begin() + 2, want.begin() + 7));
  EXPECT_EQ(cursor->next(), nullptr);  // stays at the end
}

TEST_P(FeatureQueryTest, CursorKeepsItsSnapshotWhileTheStoreChanges) {
  auto cursor = reader().open_features(FeatureQuery{});
  const std::int64_t before = cursor->matched();
  ASSERT_EQ(before, static_cast<std::int64_t>(written_.size()));
  ASSERT_NE(cursor->next(), nullptr);                  // reading has begun
  write_session(testing::sample_result(12), "later");  // a commit while the page is read
  std::int64_t rows = 1;
  while (cursor->next()) ++rows;
  EXPECT_EQ(rows, before);  // neither more rows than counted nor fewer
  cursor.reset();
  EXPECT_GT(reader().count_features(FeatureQuery{}), before);  // the snapshot ended with it
}

TEST_P(FeatureQueryTest, CursorRefusesABadQueryAndLeavesNoTransactionOpen) {
  FeatureQuery q;
  q.sort = {{"no_such_column", false}};
  EXPECT_THROW(reader().open_features(q), QueryError);
  // Every pooled connection is usable (none is left inside a read transaction): many cursors at
  // once, each beginning its own.
  std::vector<std::unique_ptr<FeatureCursor>> open;
  for (int i = 0; i < 8; ++i) open.push_back(reader().open_features(FeatureQuery{}));
  for (auto& c : open) EXPECT_EQ(c->matched(), static_cast<std::int64_t>(written_.size()));
}

TEST_P(FeatureQueryTest, CursorsMayNotTakeEveryReaderConnection) {
  std::vector<std::unique_ptr<FeatureCursor>> open;
  for (int i = 0; i < 64; ++i) {
    try {
      open.push_back(reader().open_features(FeatureQuery{}));
    } catch (const ReaderBusy& e) {
      EXPECT_NE(std::string(e.what()).find("try again"), std::string::npos) << e.what();
      break;
    }
  }
  ASSERT_GE(open.size(), 1u);
  ASSERT_LT(open.size(), 32u);  // the pool's size: some connections stay for the rest
  // Everything else is still answered while the cursors are held.
  EXPECT_EQ(reader().count_features(FeatureQuery{}), static_cast<std::int64_t>(written_.size()));
  int rows = 0;
  reader().read_features(FeatureQuery{}, [&](const FeatureRow&) { return ++rows > 0; });
  EXPECT_EQ(rows, static_cast<int>(written_.size()));
  open.pop_back();  // one client finished: another may begin
  EXPECT_NO_THROW(open.push_back(reader().open_features(FeatureQuery{})));
  EXPECT_THROW(reader().open_features(FeatureQuery{}), ReaderBusy);
}

// --- filters --------------------------------------------------------------------------------

TEST_P(FeatureQueryTest, EveryComparisonOperator) {
  using Op = Filter::Op;
  const std::pair<Op, bool (*)(int)> ops[] = {
      {Op::eq, [](int i) { return i == 10; }}, {Op::ne, [](int i) { return i != 10; }},
      {Op::lt, [](int i) { return i < 10; }},  {Op::le, [](int i) { return i <= 10; }},
      {Op::gt, [](int i) { return i > 10; }},  {Op::ge, [](int i) { return i >= 10; }}};
  for (const auto& [op, pred] : ops) {
    const auto want = expected([&](const Written& w) { return pred(w.step.index); });
    EXPECT_EQ(fids(compare("index", op, std::int64_t{10})), want) << static_cast<int>(op);
    // A numeric string literal (as from a WFS request) and a double compare the same.
    EXPECT_EQ(fids(compare("index", op, std::string("10"))), want);
    EXPECT_EQ(fids(compare("index", op, 10.0)), want);
  }
  EXPECT_EQ(fids(compare("length_m", Op::gt, std::string("0.625"))),
            expected([](const Written& w) { return w.step.length_m > 0.625; }));
  EXPECT_EQ(fids(compare("disturbed", Op::eq, std::string("true"))),
            expected([](const Written& w) { return w.step.disturbed; }));
  EXPECT_EQ(fids(compare("fid", Op::le, written_[5].fid)),
            expected([&](const Written& w) { return w.fid <= written_[5].fid; }));
}

TEST_P(FeatureQueryTest, TextComparisonWithAndWithoutCase) {
  using Op = Filter::Op;
  EXPECT_EQ(fids(compare("motion", Op::eq, std::string("forward"))),
            expected([](const Written& w) { return w.step.motion == "forward"; }));
  EXPECT_EQ(fids(compare("motion", Op::eq, std::string("FORWARD"), false)),
            expected([](const Written& w) { return lower(w.step.motion) == "forward"; }));
  EXPECT_TRUE(fids(compare("motion", Op::eq, std::string("FORWARD"))).empty());
}

TEST_P(FeatureQueryTest, Between) {
  Filter f = compare("t", Filter::Op::eq, 2.0);
  f.kind = Kind::between;
  f.value2 = std::string("5.5");
  EXPECT_EQ(fids(f), expected([](const Written& w) { return w.step.t >= 2 && w.step.t <= 5.5; }));
}

TEST_P(FeatureQueryTest, LikeWildcardsAndEscapes) {
  EXPECT_EQ(fids(like("motion", "for*")),
            expected([](const Written& w) { return w.step.motion == "forward"; }));
  EXPECT_EQ(fids(like("motion", "?orward")),
            expected([](const Written& w) { return lower(w.step.motion) == "forward"; }));
  EXPECT_EQ(fids(like("motion", "FOR*", false)),
            expected([](const Written& w) { return lower(w.step.motion) == "forward"; }));
  EXPECT_TRUE(fids(like("motion", "FOR*")).empty());
  // '%' and '_' are literal in this syntax; '\*' is a literal star.
  const auto literal =
      expected([](const Written& w) { return w.step.azimuth_source == "50%_off*x"; });
  ASSERT_EQ(literal.size(), 3u);
  EXPECT_EQ(fids(like("azimuth_source", "50%_off\\*x")), literal);
  EXPECT_EQ(fids(like("azimuth_source", "50%_OFF\\*X", false)), literal);
  EXPECT_EQ(fids(like("azimuth_source", "50*off?x")).size(), 6u);  // both special values
  Filter bad = like("azimuth_source", "ends in \\");
  EXPECT_THROW(fids(bad), QueryError);
}

TEST_P(FeatureQueryTest, IsNull) {
  Filter f;
  f.kind = Kind::is_null;
  f.column = "floor";
  EXPECT_EQ(fids(f), expected([](const Written& w) { return !w.step.floor; }));
  f.column = "time";
  EXPECT_EQ(fids(f), expected([](const Written& w) { return !w.step.time_unix; }));
  f.column = "geom";
  EXPECT_TRUE(fids(f).empty());
}

TEST_P(FeatureQueryTest, NestedAndOrNot) {
  using Op = Filter::Op;
  const Filter f = combine(
      Kind::and_,
      {combine(Kind::or_, {compare("motion", Op::eq, std::string("forward")),
                           compare("motion", Op::eq, std::string("turning"))}),
       combine(Kind::not_, {compare("disturbed", Op::eq, std::int64_t{1})}),
       combine(Kind::or_, {compare("index", Op::lt, std::int64_t{5}),
                           combine(Kind::and_, {compare("index", Op::gt, std::int64_t{20}),
                                                compare("floor", Op::eq, std::int64_t{1})})})});
  const auto want = expected([](const Written& w) {
    const auto& s = w.step;
    return (s.motion == "forward" || s.motion == "turning") && !s.disturbed &&
           (s.index < 5 || (s.index > 20 && s.floor == 1));
  });
  ASSERT_FALSE(want.empty());
  EXPECT_EQ(fids(f), want);
  EXPECT_THROW(fids(combine(Kind::not_, {})), QueryError);
  EXPECT_THROW(fids(combine(Kind::or_, {})), QueryError);
}

TEST_P(FeatureQueryTest, BboxIsExactlyTheRowsInside) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(6.499, 6.511), v(46.499, 46.511);
  for (int k = 0; k < 40; ++k) {
    double a = u(rng), c = u(rng), b = v(rng), d = v(rng);
    if (a > c) std::swap(a, c);
    if (b > d) std::swap(b, d);
    const auto want = expected([&](const Written& w) {
      return w.step.lon >= a && w.step.lon <= c && w.step.lat >= b && w.step.lat <= d;
    });
    EXPECT_EQ(fids(bbox(a, b, c, d)), want) << a << "," << b << "," << c << "," << d;
  }
  // Edges are inclusive, and a point a hair outside (less than the R-tree's float rounding)
  // stays outside.
  const auto& p = written_[10].step;
  EXPECT_EQ(fids(bbox(p.lon, p.lat, p.lon, p.lat)), std::vector<std::int64_t>{written_[10].fid});
  const auto east = fids(bbox(p.lon + 1e-11, p.lat - 1, p.lon + 1, p.lat + 1));
  EXPECT_EQ(std::count(east.begin(), east.end(), written_[10].fid), 0);
  EXPECT_TRUE(fids(bbox(p.lon + 1e-11, p.lat - 1e-11, p.lon + 2e-11, p.lat + 1e-11)).empty());
  // Across the antimeridian.
  const auto across = expected([](const Written& w) { return std::abs(w.step.lon) > 179; });
  ASSERT_EQ(across.size(), 2u);
  EXPECT_EQ(fids(bbox(179.9, -5, -179.9, 5)), across);
  EXPECT_THROW(fids(bbox(0, 5, 1, 4)), QueryError);
  EXPECT_THROW(fids(bbox(0, NAN, 1, 4)), QueryError);
}

TEST_P(FeatureQueryTest, IntersectsIsExactlyTheRowsInsideAPolygon) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(6.499, 6.511), v(46.499, 46.511);
  for (int k = 0; k < 30; ++k) {
    std::array<std::array<double, 2>, 3> t;
    for (auto& p : t) p = {u(rng), v(rng)};
    // Inside (or on) a triangle: the same side of its three edges, by the sign of cross products.
    const auto side = [](const std::array<double, 2>& a, const std::array<double, 2>& b, double x,
                         double y) {
      return (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
    };
    const auto want = expected([&](const Written& w) {
      const double x = w.step.lon, y = w.step.lat;
      const double d1 = side(t[0], t[1], x, y), d2 = side(t[1], t[2], x, y),
                   d3 = side(t[2], t[0], x, y);
      return !((d1 < 0 || d2 < 0 || d3 < 0) && (d1 > 0 || d2 > 0 || d3 > 0));
    });
    Filter f;
    f.kind = Kind::intersects;
    f.shape.parts = {{t[0], t[1], t[2]}};
    EXPECT_EQ(fids(f), want) << k;
  }
  Filter none;
  none.kind = Kind::intersects;  // no positions
  EXPECT_THROW(fids(none), QueryError);
}

TEST_P(FeatureQueryTest, LinesMeetABoxOrAPolygonExactlyNotByTheirEnvelope) {
  // A line going north-east: its envelope covers the box's corner area, the line does not.
  const auto id = write_session(testing::sample_result(12, 7.0, 47.0), "line");
  FeatureQuery q;
  q.table = FeatureTable::trajectories;
  q.session_id = id;
  const auto line = fids(q);
  ASSERT_EQ(line.size(), 1u);
  q.filter = bbox(7.0001, 47.00000, 7.00012, 47.00002);  // south-east of the line
  EXPECT_TRUE(fids(q).empty());
  q.filter = bbox(7.00005, 47.00004, 7.00006, 47.00006);  // astride it
  EXPECT_EQ(fids(q), line);
  Filter f;
  f.kind = Kind::intersects;
  f.shape.parts = {{{7.0001, 47.0}, {7.00013, 47.0}, {7.00013, 47.00003}}};
  q.filter = f;
  EXPECT_TRUE(fids(q).empty());
  f.shape.parts = {{{7.00005, 47.0}, {7.00013, 47.0}, {7.00005, 47.00008}}};
  q.filter = f;
  EXPECT_EQ(fids(q), line);
}

TEST_P(FeatureQueryTest, ResourceIdsIncludingLongLists) {
  Filter f;
  f.kind = Kind::resource_id;
  f.ids = {written_[3].fid, written_[50].fid, 987654};
  EXPECT_EQ(fids(f), (std::vector<std::int64_t>{written_[3].fid, written_[50].fid}));
  f.ids.clear();
  EXPECT_TRUE(fids(f).empty());
  for (std::int64_t i = 2000; i > 0; --i) f.ids.push_back(i);  // several IN chunks
  EXPECT_EQ(fids(f), expected([](const Written&) { return true; }));
}

TEST_P(FeatureQueryTest, DuringWithOpenEnds) {
  const double from = 1.7e9 + 1000 + 3, to = 1.7e9 + 2000 + 4.5;
  auto in = [](std::optional<double> a, std::optional<double> b) {
    return [a, b](const Written& w) {
      return w.step.time_unix && (!a || *w.step.time_unix >= *a) && (!b || *w.step.time_unix <= *b);
    };
  };
  EXPECT_EQ(fids(during(from, to)), expected(in(from, to)));
  EXPECT_EQ(fids(during(from, std::nullopt)), expected(in(from, std::nullopt)));
  EXPECT_EQ(fids(during(std::nullopt, to)), expected(in(std::nullopt, to)));
  EXPECT_EQ(fids(during(std::nullopt, std::nullopt)), expected(in(std::nullopt, std::nullopt)));
  EXPECT_THROW(fids(during(to, from)), QueryError);
  FeatureQuery q;
  q.table = FeatureTable::control_points;
  q.filter = during(from, to);
  EXPECT_THROW(reader().count_features(q), QueryError);
}

TEST_P(FeatureQueryTest, DatetimeComparesAsTimeWhateverTheLiteral) {
  using Op = Filter::Op;
  const double at = 1.7e9 + 1000 + 5;  // session 1, t = 5
  const auto want = expected([&](const Written& w) { return w.step.time_unix >= at; });
  EXPECT_EQ(fids(compare("time", Op::ge, at)), want);
  EXPECT_EQ(fids(compare("time", Op::ge, iso_utc(at))), want);
  // Without milliseconds, and with an offset: the same instant.
  const std::string iso = iso_utc(at);  // 2023-11-14T22:30:05.000Z
  EXPECT_EQ(fids(compare("time", Op::ge, iso.substr(0, 19) + "Z")), want);
  const std::string plus_one = iso.substr(0, 11) +
                               std::to_string(std::stoi(iso.substr(11, 2)) + 1) +
                               iso.substr(13, 6) + "+01:00";
  EXPECT_EQ(fids(compare("time", Op::ge, plus_one)), want);
  EXPECT_THROW(fids(compare("time", Op::ge, std::string("yesterday"))), QueryError);
  EXPECT_THROW(fids(compare("time", Op::ge, std::string("2024-02-30"))), QueryError);
}

TEST_P(FeatureQueryTest, SessionFilter) {
  for (const auto& id : sessions_) {
    const auto want = expected([&](const Written& w) { return w.session_id == id; });
    EXPECT_EQ(fids(Filter{}, id), want);
    FeatureQuery q;
    q.session_id = id;
    q.start_index = 10;
    q.count = 5;
    EXPECT_EQ(fids(q), std::vector<std::int64_t>(want.begin() + 10, want.begin() + 15));
    // with a filter and another order
    q.filter = compare("disturbed", Filter::Op::eq, std::int64_t{0});
    q.sort = {{"index", true}};
    q.start_index = 0;
    q.count = -1;
    auto sub = expected([&](const Written& w) { return w.session_id == id && !w.step.disturbed; });
    std::reverse(sub.begin(), sub.end());
    EXPECT_EQ(fids(q), sub);
  }
  EXPECT_TRUE(fids(Filter{}, "no-such-session").empty());
}

// --- order and paging -----------------------------------------------------------------------

TEST_P(FeatureQueryTest, SortAscDescWithFidTiebreak) {
  for (const bool desc : {false, true}) {
    FeatureQuery q;
    q.sort = {{"motion", desc}, {"floor", false}};
    auto want = written_;
    std::stable_sort(want.begin(), want.end(), [&](const Written& a, const Written& b) {
      if (a.step.motion != b.step.motion)
        return desc ? a.step.motion > b.step.motion : a.step.motion < b.step.motion;
      return a.step.floor.value_or(-1) < b.step.floor.value_or(-1);  // NULL first
    });
    std::vector<std::int64_t> ids;
    for (const auto& w : want) ids.push_back(w.fid);
    EXPECT_EQ(fids(q), ids) << (desc ? "desc" : "asc");
  }
  FeatureQuery q;
  q.sort = {{"fid", true}, {"motion", false}};
  auto all = expected([](const Written&) { return true; });
  std::reverse(all.begin(), all.end());
  EXPECT_EQ(fids(q), all);
}

TEST_P(FeatureQueryTest, PagesCoverEveryRowOnceInOrder) {
  for (const auto& sort : {std::vector<SortKey>{}, std::vector<SortKey>{{"motion", true}},
                           std::vector<SortKey>{{"disturbed", false}, {"t", true}}}) {
    FeatureQuery q;
    q.sort = sort;
    const auto whole = fids(q);
    ASSERT_EQ(whole.size(), written_.size());
    std::vector<std::int64_t> paged;
    q.count = 7;
    for (q.start_index = 0; q.start_index < 100; q.start_index += 7) {
      const auto page = fids(q);
      EXPECT_LE(page.size(), 7u);
      paged.insert(paged.end(), page.begin(), page.end());
    }
    EXPECT_EQ(paged, whole);
    EXPECT_EQ(std::set<std::int64_t>(paged.begin(), paged.end()).size(), paged.size());
    EXPECT_EQ(reader().count_features(q), static_cast<std::int64_t>(written_.size()));
  }
  FeatureQuery q;
  q.count = 0;
  EXPECT_TRUE(fids(q).empty());
  q.start_index = 1000;
  q.count = 10;
  EXPECT_TRUE(fids(q).empty());
}

// --- errors and hostile input -----------------------------------------------------------------

TEST_P(FeatureQueryTest, UnknownPropertiesAndTypeMismatchesAreQueryErrors) {
  try {
    fids(compare("nope", Filter::Op::eq, std::int64_t{1}));
    FAIL() << "no error";
  } catch (const QueryError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown property 'nope' of steps (expected fid, "
                                         "session_id, index, t, time"),
              std::string::npos)
        << e.what();
  }
  try {
    fids(compare("index", Filter::Op::eq, std::string("abc")));
    FAIL() << "no error";
  } catch (const QueryError& e) {
    EXPECT_NE(std::string(e.what()).find("'index' of steps is integer; 'abc' is not a number"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(fids(compare("length_m", Filter::Op::lt, std::string("1m"))), QueryError);
  EXPECT_THROW(fids(compare("disturbed", Filter::Op::eq, std::string("maybe"))), QueryError);
  EXPECT_THROW(fids(compare("index", Filter::Op::eq, FeatureValue{})), QueryError);
  EXPECT_THROW(fids(like("index", "1*")), QueryError);
  EXPECT_THROW(fids(compare("geom", Filter::Op::eq, std::string("x"))), QueryError);
  FeatureQuery q;
  q.sort = {{"nope", false}};
  EXPECT_THROW(fids(q), QueryError);
  q.sort.clear();
  q.start_index = -1;
  EXPECT_THROW(fids(q), QueryError);
  q.start_index = 0;
  q.table = FeatureTable::trajectories;
  q.filter = compare("motion", Filter::Op::eq, std::string("forward"));  // a steps column
  EXPECT_THROW(reader().count_features(q), QueryError);
}

TEST_P(FeatureQueryTest, InjectionAttemptsMatchNothingAndChangeNothing) {
  const std::string evil = "'; DROP TABLE steps; --";
  EXPECT_TRUE(fids(compare("motion", Filter::Op::eq, evil)).empty());
  EXPECT_TRUE(fids(like("motion", evil)).empty());
  EXPECT_TRUE(fids(Filter{}, evil).empty());
  EXPECT_TRUE(fids(compare("session_id", Filter::Op::eq, std::string("x\" OR 1=1 --"))).empty());
  EXPECT_THROW(fids(compare("motion\" = motion OR \"a", Filter::Op::eq, evil)), QueryError);
  EXPECT_THROW(fids(compare("time", Filter::Op::eq, evil)), QueryError);
  FeatureQuery q;
  q.sort = {{"motion; DROP TABLE steps", false}};
  EXPECT_THROW(fids(q), QueryError);
  EXPECT_EQ(reader().count_features(FeatureQuery{}), static_cast<std::int64_t>(written_.size()));
  if (postgres()) {
    pg::Connection c(spec_);
    EXPECT_EQ(c.exec("SELECT count(*) FROM steps").text(0, 0), std::to_string(written_.size()));
  } else {
    EXPECT_EQ(testing::query_one(gpkg(), "SELECT count(*) FROM steps"),
              std::to_string(written_.size()));
  }
}

// --- extents ----------------------------------------------------------------------------------

TEST_P(FeatureQueryTest, ExtentAndTimeExtent) {
  const auto e = reader().extent(FeatureTable::steps);
  ASSERT_TRUE(e);
  double min_lon = 1e9, min_lat = 1e9, max_lon = -1e9, max_lat = -1e9;
  double first = 1e18, last = -1e18;
  for (const auto& w : written_) {
    min_lon = std::min(min_lon, w.step.lon), max_lon = std::max(max_lon, w.step.lon);
    min_lat = std::min(min_lat, w.step.lat), max_lat = std::max(max_lat, w.step.lat);
    if (w.step.time_unix)
      first = std::min(first, *w.step.time_unix), last = std::max(last, *w.step.time_unix);
  }
  EXPECT_DOUBLE_EQ((*e)[0], min_lon);
  EXPECT_DOUBLE_EQ((*e)[1], min_lat);
  EXPECT_DOUBLE_EQ((*e)[2], max_lon);
  EXPECT_DOUBLE_EQ((*e)[3], max_lat);
  const auto te = reader().time_extent(FeatureTable::steps);
  ASSERT_TRUE(te);
  EXPECT_EQ((*te)[0], iso_utc(first));
  EXPECT_EQ((*te)[1], iso_utc(last));
  EXPECT_FALSE(reader().time_extent(FeatureTable::control_points));  // no UTC time there
}

using EmptyStoreTest = StoreTest;

TEST_P(EmptyStoreTest, ExtentsOfAnEmptyStoreAreNone) {
  for (const auto t : {FeatureTable::steps, FeatureTable::trajectories, FeatureTable::gnss_fixes,
                       FeatureTable::control_points}) {
    EXPECT_FALSE(store_->features().extent(t)) << to_string(t);
    EXPECT_FALSE(store_->features().time_extent(t)) << to_string(t);
    FeatureQuery q;
    q.table = t;
    EXPECT_EQ(store_->features().count_features(q), 0);
  }
}

TEST_P(FeatureQueryTest, ExtentFallsBackToTheRtree) {
  if (postgres())
    GTEST_SKIP() << "gpkg_contents and the R-tree are the GeoPackage's; PostGIS's extent is the "
                    "sessions' (session_extents), which the store always writes";
  // Another tool may leave gpkg_contents without an extent.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(gpkg().c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE gpkg_contents SET min_x = NULL WHERE table_name = 'steps'",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  const auto e = reader().extent(FeatureTable::steps);
  ASSERT_TRUE(e);
  EXPECT_NEAR((*e)[0], -179.95, 1e-4);  // float32 in the R-tree
  EXPECT_NEAR((*e)[2], 179.95, 1e-4);
}

// --- many readers ---------------------------------------------------------------------------

TEST_P(FeatureQueryTest, ManyConcurrentReaders) {
  const auto want = expected([](const Written& w) { return w.step.motion == "forward"; });
  std::vector<std::thread> threads;
  std::atomic<int> wrong{0};
  for (int i = 0; i < 32; ++i)
    threads.emplace_back([&] {
      for (int k = 0; k < 10; ++k) {
        FeatureQuery q;
        q.filter = compare("motion", Filter::Op::eq, std::string("forward"));
        std::vector<std::int64_t> got;
        // Slow visitors hold their connections: the pool must open more, not serialise.
        store_->features().read_features(q, [&](const FeatureRow& r) {
          got.push_back(r.fid);
          return true;
        });
        if (got != want) ++wrong;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(wrong.load(), 0);
}

// --- the geometry decoder -----------------------------------------------------------------

TEST(GpkgCoordinates, DecodesPointsLinesAndRefusesGarbage) {
  const auto p = gpkg_coordinates(gpkg_point_z(6.5, 46.5, 401));
  ASSERT_TRUE(p);
  EXPECT_EQ(*p, (std::vector<std::array<double, 3>>{{6.5, 46.5, 401}}));
  const auto q = gpkg_coordinates(gpkg_point(6.5, 46.5));
  ASSERT_TRUE(q);
  EXPECT_EQ(*q, (std::vector<std::array<double, 3>>{{6.5, 46.5, 0}}));
  const std::vector<std::array<double, 3>> line = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  EXPECT_EQ(gpkg_coordinates(gpkg_line_string_z(line)), line);
  EXPECT_FALSE(gpkg_coordinates("not a geometry"));
  auto cut = gpkg_line_string_z(line);
  cut.resize(cut.size() - 4);
  EXPECT_FALSE(gpkg_coordinates(cut));
}

TRAVERSE_ON_EVERY_STORE(FeatureQueryTest);
TRAVERSE_ON_EVERY_STORE(EmptyStoreTest);

}  // namespace
}  // namespace traverse::db
