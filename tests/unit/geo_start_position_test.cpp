// Where a session starts on the Earth: what the declination and the building's walls are looked
// up by, before the walk is reconstructed.
#include <gtest/gtest.h>

#include <cmath>

#include "geo/start_position.hpp"

namespace traverse::geo {
namespace {

void add_fix(engine::Session& s, double t, double lat, double lon, double h_acc_m,
             double alt = engine::kNaN) {
  auto& g = s.gnss;
  g.t.push_back(t);
  g.lat.push_back(lat);
  g.lon.push_back(lon);
  g.alt.push_back(alt);
  g.h_acc_m.push_back(h_acc_m);
  g.v_acc_m.push_back(engine::kNaN);
  g.speed_mps.push_back(engine::kNaN);
  g.course_deg.push_back(engine::kNaN);
}

TEST(StartPosition, AWalkInItsOwnFrameHasNone) {
  engine::Session s;
  EXPECT_FALSE(start_position(s));
  add_fix(s, 1, engine::kNaN, engine::kNaN, 5);
  add_fix(s, 2, 95.0, 6.6, 5);  // not on the Earth
  EXPECT_FALSE(start_position(s));
}

TEST(StartPosition, TheEarliestControlPointWinsOverFixesAndTheOrderListed) {
  engine::Session s;
  add_fix(s, 0.5, 46.0, 6.0, 3, 400);
  engine::ControlPoint late, early;
  late.t = 90;
  late.lat = 46.52;
  late.lon = 6.63;
  early.t = 10;
  early.lat = 46.51;
  early.lon = 6.62;
  early.alt = 372;
  s.control_points = {late, early};
  const auto p = start_position(s, 30.0);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->lat_deg, 46.51);
  EXPECT_EQ(p->lon_deg, 6.62);
  EXPECT_EQ(p->height_m, 372);
  EXPECT_EQ(p->t, 10);
}

TEST(StartPosition, ABoundedLookupWaitsForAFixKnownWellEnough) {
  engine::Session s;
  add_fix(s, 1, 46.50, 6.60, engine::kNaN, 410);  // no accuracy reported
  add_fix(s, 2, 46.51, 6.61, 65);
  add_fix(s, 3, 46.52, 6.62, 12);
  const auto any = start_position(s);
  ASSERT_TRUE(any);
  EXPECT_EQ(any->t, 1);
  EXPECT_EQ(any->height_m, 410);
  const auto near = start_position(s, 30.0);
  ASSERT_TRUE(near);
  EXPECT_EQ(near->t, 3);
  EXPECT_EQ(near->lat_deg, 46.52);
  EXPECT_EQ(near->height_m, 0);  // not reported: 0
  EXPECT_FALSE(start_position(s, 10.0));
}

TEST(StartPosition, PlacesNeedsAnAccuracyOnlyWhenBounded) {
  EXPECT_TRUE(places(46.5, 6.6, engine::kNaN));
  EXPECT_FALSE(places(46.5, 6.6, engine::kNaN, 30.0));
  EXPECT_TRUE(places(46.5, 6.6, 30.0, 30.0));
  EXPECT_FALSE(places(46.5, 6.6, 30.5, 30.0));
  EXPECT_FALSE(places(46.5, 181.0, 3.0));
}

}  // namespace
}  // namespace traverse::geo
