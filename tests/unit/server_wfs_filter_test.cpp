// FES 2.0 / Filter 1.1 to db::Filter: every operator, nesting, literal types, boxes in every axis
// order, and the errors (with locators) for bad filters and XML attacks.
#include <gtest/gtest.h>

#include <cmath>

#include "server/wfs/filter.hpp"
#include "server/wfs/xml.hpp"

namespace traverse::server {
namespace {

using db::Filter;

FilterContext steps_context() {
  FilterContext c;
  c.schema = &db::feature_schema(db::FeatureTable::steps);
  c.default_crs = CrsName{4326, true};
  c.offered = {4326, 3857, 2056};
  return c;
}

Filter parse(const std::string& body, const FilterContext& c = steps_context()) {
  return filter_from_xml(parse_xml("<fes:Filter xmlns:fes=\"http://www.opengis.net/fes/2.0\" "
                                   "xmlns:gml=\"http://www.opengis.net/gml/3.2\">" +
                                       body + "</fes:Filter>",
                                   "filter"),
                         c);
}

WfsException error_of(const std::string& body) {
  try {
    parse(body);
  } catch (const WfsException& e) {
    return e;
  }
  return WfsException("none", "", "no error");
}

std::string cmp(const char* op, const char* prop, const char* value) {
  return std::string("<fes:") + op + "><fes:ValueReference>" + prop +
         "</fes:ValueReference><fes:Literal>" + value + "</fes:Literal></fes:" + op + ">";
}

TEST(WfsFilter, EveryComparisonOperator) {
  const std::pair<const char*, Filter::Op> ops[] = {
      {"PropertyIsEqualTo", Filter::Op::eq},
      {"PropertyIsNotEqualTo", Filter::Op::ne},
      {"PropertyIsLessThan", Filter::Op::lt},
      {"PropertyIsLessThanOrEqualTo", Filter::Op::le},
      {"PropertyIsGreaterThan", Filter::Op::gt},
      {"PropertyIsGreaterThanOrEqualTo", Filter::Op::ge}};
  for (const auto& [name, op] : ops) {
    const Filter f = parse(cmp(name, "traverse:length_m", "0.75"));
    EXPECT_EQ(f.kind, Filter::Kind::compare) << name;
    EXPECT_EQ(f.op, op) << name;
    EXPECT_EQ(f.column, "length_m");
    EXPECT_DOUBLE_EQ(std::get<double>(f.value), 0.75);
  }
  // Literals take the column's type.
  EXPECT_EQ(std::get<std::int64_t>(parse(cmp("PropertyIsEqualTo", "floor", "2")).value), 2);
  EXPECT_EQ(std::get<std::int64_t>(parse(cmp("PropertyIsEqualTo", "disturbed", "true")).value), 1);
  EXPECT_EQ(std::get<std::string>(parse(cmp("PropertyIsEqualTo", "session_id", "abc")).value),
            "abc");
  EXPECT_EQ(std::get<std::string>(
                parse(cmp("PropertyIsGreaterThan", "time", "2026-06-01T11:00:00+02:00")).value),
            "2026-06-01T09:00:00.000Z");
  // Literal first: the operator turns round.
  const Filter swapped = parse(
      "<fes:PropertyIsLessThan><fes:Literal>3</fes:Literal><fes:ValueReference>floor</"
      "fes:ValueReference>"
      "</fes:PropertyIsLessThan>");
  EXPECT_EQ(swapped.op, Filter::Op::gt);
  const Filter nocase = parse(
      "<fes:PropertyIsEqualTo matchCase=\"false\"><fes:ValueReference>motion</fes:ValueReference>"
      "<fes:Literal>Forward</fes:Literal></fes:PropertyIsEqualTo>");
  EXPECT_FALSE(nocase.match_case);
}

TEST(WfsFilter, BetweenLikeNull) {
  const Filter b = parse(
      "<fes:PropertyIsBetween><fes:ValueReference>azimuth_deg</fes:ValueReference>"
      "<fes:LowerBoundary><fes:Literal>10</fes:Literal></fes:LowerBoundary>"
      "<fes:UpperBoundary><fes:Literal>20.5</fes:Literal></fes:UpperBoundary></"
      "fes:PropertyIsBetween>");
  EXPECT_EQ(b.kind, Filter::Kind::between);
  EXPECT_DOUBLE_EQ(std::get<double>(b.value), 10);
  EXPECT_DOUBLE_EQ(std::get<double>(b.value2), 20.5);
  // Client wildcards in the store's convention; the store's own specials escaped.
  const Filter l = parse(
      "<fes:PropertyIsLike wildCard=\"%\" singleChar=\"_\" escapeChar=\"!\">"
      "<fes:ValueReference>motion</fes:ValueReference><fes:Literal>st%_up!%*</fes:Literal>"
      "</fes:PropertyIsLike>");
  EXPECT_EQ(l.kind, Filter::Kind::like);
  EXPECT_EQ(std::get<std::string>(l.value), "st*?up%\\*");
  const Filter n = parse(
      "<fes:PropertyIsNull><fes:ValueReference>floor</fes:ValueReference></fes:PropertyIsNull>");
  EXPECT_EQ(n.kind, Filter::Kind::is_null);
  EXPECT_EQ(n.column, "floor");
}

TEST(WfsFilter, LogicalNesting) {
  const Filter f =
      parse("<fes:And>" + cmp("PropertyIsEqualTo", "motion", "forward") + "<fes:Or>" +
            cmp("PropertyIsLessThan", "floor", "1") + "<fes:Not>" +
            cmp("PropertyIsEqualTo", "disturbed", "true") + "</fes:Not></fes:Or></fes:And>");
  ASSERT_EQ(f.kind, Filter::Kind::and_);
  ASSERT_EQ(f.children.size(), 2u);
  EXPECT_EQ(f.children[0].kind, Filter::Kind::compare);
  ASSERT_EQ(f.children[1].kind, Filter::Kind::or_);
  ASSERT_EQ(f.children[1].children.size(), 2u);
  EXPECT_EQ(f.children[1].children[1].kind, Filter::Kind::not_);
  EXPECT_EQ(f.children[1].children[1].children.at(0).column, "disturbed");
}

TEST(WfsFilter, ResourceIdsOfThisTypeOnly) {
  const Filter f = parse(
      "<fes:ResourceId rid=\"steps.4\"/><fes:ResourceId rid=\"gnss_fixes.5\"/>"
      "<fes:ResourceId rid=\"steps.9\"/>");
  EXPECT_EQ(f.kind, Filter::Kind::resource_id);
  EXPECT_EQ(f.ids, (std::vector<std::int64_t>{4, 9}));
  // Filter 1.1 forms.
  EXPECT_EQ(parse("<ogc:FeatureId xmlns:ogc=\"x\" fid=\"steps.2\"/>").ids,
            std::vector<std::int64_t>{2});
  EXPECT_EQ(parse("<ogc:GmlObjectId xmlns:ogc=\"x\" gml:id=\"steps.3\"/>").ids,
            std::vector<std::int64_t>{3});
  EXPECT_EQ(parse("<fes:ResourceId rid=\"trajectories.1\"/>").ids, std::vector<std::int64_t>{-1});
}

TEST(WfsFilter, BboxInEveryAxisOrder) {
  const char* lat_lon =
      "<fes:BBOX><fes:ValueReference>geom</fes:ValueReference><gml:Envelope "
      "srsName=\"urn:ogc:def:crs:EPSG::4326\"><gml:lowerCorner>46.5 6.6</gml:lowerCorner>"
      "<gml:upperCorner>46.6 6.7</gml:upperCorner></gml:Envelope></fes:BBOX>";
  const char* lon_lat =
      "<fes:BBOX><gml:Envelope srsName=\"EPSG:4326\"><gml:lowerCorner>6.6 46.5</gml:lowerCorner>"
      "<gml:upperCorner>6.7 46.6</gml:upperCorner></gml:Envelope></fes:BBOX>";
  for (const char* xml : {lat_lon, lon_lat}) {
    const Filter f = parse(xml);
    ASSERT_EQ(f.kind, Filter::Kind::bbox);
    EXPECT_DOUBLE_EQ(f.bbox[0], 6.6);
    EXPECT_DOUBLE_EQ(f.bbox[1], 46.5);
    EXPECT_DOUBLE_EQ(f.bbox[2], 6.7);
    EXPECT_DOUBLE_EQ(f.bbox[3], 46.6);
  }
  // LV95 (E, N in every form) around Bern's origin.
  const Filter lv95 = parse(
      "<fes:BBOX><gml:Envelope srsName=\"http://www.opengis.net/def/crs/EPSG/0/2056\">"
      "<gml:lowerCorner>2599000 1199000</gml:lowerCorner><gml:upperCorner>2601000 1201000"
      "</gml:upperCorner></gml:Envelope></fes:BBOX>");
  // A projected box is no lon/lat box: it is compared by its outline, the edges densified.
  ASSERT_EQ(lv95.kind, Filter::Kind::intersects);
  ASSERT_EQ(lv95.shape.type, db::Shape::Type::polygon);
  ASSERT_EQ(lv95.shape.parts.size(), 1u);
  const auto& ring = lv95.shape.parts[0];
  ASSERT_EQ(ring.size(), 64u);
  EXPECT_NEAR(ring[0][0], 7.425, 0.01);  // the lower left corner, first
  EXPECT_NEAR(ring[0][1], 46.942, 0.01);
  EXPECT_NEAR(lv95.bbox[0], 7.425, 0.01);  // and the envelope, for the R-tree
  EXPECT_LT(lv95.bbox[0], 7.4386);
  EXPECT_GT(lv95.bbox[2], 7.4386);
  EXPECT_LT(lv95.bbox[1], 46.9511);
  EXPECT_GT(lv95.bbox[3], 46.9511);
  // West of Bern grid north is turned from true north: the corners are no lon/lat box's.
  const Filter west = bbox_from_kvp("2537000,1151000,2539000,1153000,EPSG:2056", steps_context());
  ASSERT_EQ(west.kind, Filter::Kind::intersects);
  const auto& w = west.shape.parts[0];
  EXPECT_GT(std::abs(w[16][1] - w[0][1]), 1e-4);  // lower right vs lower left latitude
  // KVP BBOX: default CRS (lat/lon for 2.0), explicit CRS forms.
  const FilterContext c = steps_context();
  const Filter kvp = bbox_from_kvp("46.5,6.6,46.6,6.7", c);
  EXPECT_DOUBLE_EQ(kvp.bbox[0], 6.6);
  const Filter kvp2 = bbox_from_kvp("6.6,46.5,6.7,46.6,EPSG:4326", c);
  EXPECT_DOUBLE_EQ(kvp2.bbox[1], 46.5);
  const Filter merc = bbox_from_kvp("734000,5860000,736000,5862000,urn:ogc:def:crs:EPSG::3857", c);
  EXPECT_EQ(merc.kind, Filter::Kind::bbox);  // a Mercator box is a lon/lat box
  EXPECT_NEAR(merc.bbox[0], 6.5936, 1e-3);
  EXPECT_NEAR(merc.bbox[1], 46.5044, 1e-2);
  try {
    bbox_from_kvp("1,2,3,4,EPSG:32632", c);
    FAIL() << "an EPSG code not offered was accepted";
  } catch (const WfsException& e) {
    EXPECT_EQ(e.locator, "bbox");
  }
  EXPECT_THROW(bbox_from_kvp("1,2,3", c), WfsException);
  EXPECT_THROW(bbox_from_kvp("46.6,6.6,46.5,6.7", c), WfsException);  // min > max
}

TEST(WfsFilter, IntersectsKeepsTheGeometryInLonLat) {
  // A triangle in lat/lon order (the URN form of 4326), closed as GML rings are.
  const Filter tri = parse(
      "<fes:Intersects><fes:ValueReference>geom</fes:ValueReference><gml:Polygon gml:id=\"p\" "
      "srsName=\"urn:ogc:def:crs:EPSG::4326\"><gml:exterior><gml:LinearRing><gml:posList>"
      "46.5 6.6 46.5 6.7 46.6 6.6 46.5 6.6</gml:posList></gml:LinearRing></gml:exterior>"
      "</gml:Polygon></fes:Intersects>");
  ASSERT_EQ(tri.kind, Filter::Kind::intersects);
  EXPECT_EQ(tri.shape.type, db::Shape::Type::polygon);
  ASSERT_EQ(tri.shape.parts.size(), 1u);
  ASSERT_EQ(tri.shape.parts[0].size(), 4u);
  EXPECT_DOUBLE_EQ(tri.shape.parts[0][1][0], 6.7);  // lon first once parsed
  EXPECT_DOUBLE_EQ(tri.shape.parts[0][1][1], 46.5);
  // A hole (GML 2 names and gml:coordinates, x/y order).
  const Filter holed = parse(
      "<fes:Intersects><gml:Polygon srsName=\"EPSG:4326\"><gml:outerBoundaryIs><gml:LinearRing>"
      "<gml:coordinates>0,0 10,0 10,10 0,10 0,0</gml:coordinates></gml:LinearRing>"
      "</gml:outerBoundaryIs><gml:innerBoundaryIs><gml:LinearRing><gml:coordinates>4,4 6,4 6,6 "
      "4,6 4,4</gml:coordinates></gml:LinearRing></gml:innerBoundaryIs></gml:Polygon>"
      "</fes:Intersects>");
  ASSERT_EQ(holed.shape.parts.size(), 2u);
  EXPECT_DOUBLE_EQ(holed.shape.parts[1][2][0], 6);
  // A line in LV95: each position reprojected (Bern's origin is 7.4386 E, 46.9511 N).
  const Filter lv95 = parse(
      "<fes:Intersects><gml:LineString srsName=\"EPSG:2056\"><gml:posList srsDimension=\"3\">"
      "2600000 1200000 540 2600100 1200100 541</gml:posList></gml:LineString></fes:Intersects>");
  EXPECT_EQ(lv95.shape.type, db::Shape::Type::line);
  ASSERT_EQ(lv95.shape.parts.at(0).size(), 2u);
  EXPECT_NEAR(lv95.shape.parts[0][0][0], 7.43863, 1e-4);
  EXPECT_NEAR(lv95.shape.parts[0][0][1], 46.95108, 1e-4);
  EXPECT_GT(lv95.shape.parts[0][1][0], lv95.shape.parts[0][0][0]);
  // An envelope under Intersects is a polygon of its four corners.
  const Filter env = parse(
      "<fes:Intersects><gml:Envelope srsName=\"EPSG:4326\"><gml:lowerCorner>6.6 46.5"
      "</gml:lowerCorner><gml:upperCorner>6.7 46.6</gml:upperCorner></gml:Envelope>"
      "</fes:Intersects>");
  EXPECT_EQ(env.kind, Filter::Kind::intersects);
  EXPECT_EQ(env.shape.parts.at(0).size(), 4u);
  const Filter pt = parse(
      "<fes:Intersects><gml:Point srsName=\"EPSG:4326\"><gml:pos>6.6 46.5</gml:pos></gml:Point>"
      "</fes:Intersects>");
  EXPECT_EQ(pt.shape.type, db::Shape::Type::point);
  // Errors name what is wrong.
  const auto msg = [](const std::string& xml) { return std::string(error_of(xml).what()); };
  EXPECT_NE(msg("<fes:Intersects><gml:Polygon><gml:exterior><gml:LinearRing><gml:posList>1 2 3 "
                "4</gml:posList></gml:LinearRing></gml:exterior></gml:Polygon></fes:Intersects>")
                .find("at least 3 positions"),
            std::string::npos);
  EXPECT_NE(msg("<fes:Intersects><gml:Curve/></fes:Intersects>").find("Intersects takes"),
            std::string::npos);
  EXPECT_NE(msg("<fes:Intersects><gml:Point srsName=\"EPSG:32632\"><gml:pos>1 2</gml:pos>"
                "</gml:Point></fes:Intersects>")
                .find("not offered"),
            std::string::npos);
  EXPECT_NE(msg("<fes:Intersects><gml:LineString><gml:posList>1 2 3</gml:posList>"
                "</gml:LineString></fes:Intersects>")
                .find("no whole number of positions"),
            std::string::npos);
}

TEST(WfsFilter, TemporalDuringOnTheTimeColumn) {
  const Filter f = parse(
      "<fes:During><fes:ValueReference>time</fes:ValueReference><gml:TimePeriod gml:id=\"p\">"
      "<gml:beginPosition>2026-06-01T09:00:00Z</gml:beginPosition>"
      "<gml:endPosition>2026-06-01T09:05:00Z</gml:endPosition></gml:TimePeriod></fes:During>");
  EXPECT_EQ(f.kind, Filter::Kind::during);
  ASSERT_TRUE(f.from_unix && f.to_unix);
  EXPECT_DOUBLE_EQ(*f.to_unix - *f.from_unix, 300);
  const Filter after = parse(
      "<fes:After><fes:ValueReference>time</fes:ValueReference><gml:TimeInstant gml:id=\"i\">"
      "<gml:timePosition>2026-06-01T09:00:00</gml:timePosition></gml:TimeInstant></fes:After>");
  EXPECT_TRUE(after.from_unix);
  EXPECT_FALSE(after.to_unix);
  EXPECT_EQ(error_of("<fes:During><fes:ValueReference>t</fes:ValueReference><gml:TimePeriod>"
                     "<gml:beginPosition>2026-06-01T09:00:00Z</gml:beginPosition><gml:endPosition>"
                     "2026-06-01T09:05:00Z</gml:endPosition></gml:TimePeriod></fes:During>")
                .code,
            "InvalidParameterValue");
}

TEST(WfsFilter, ErrorsSayWhereAndWhat) {
  WfsException e = error_of(cmp("PropertyIsEqualTo", "nope", "1"));
  EXPECT_EQ(e.code, "InvalidParameterValue");
  EXPECT_EQ(e.locator, "filter");
  EXPECT_NE(std::string(e.what()).find("unknown property 'nope'"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("line 1"), std::string::npos) << e.what();
  e = error_of(cmp("PropertyIsEqualTo", "floor", "two"));
  EXPECT_NE(std::string(e.what()).find("floor is an integer"), std::string::npos) << e.what();
  e = error_of("<fes:Beyond/>");
  EXPECT_EQ(e.code, "OperationProcessingFailed");
  e = error_of("<fes:Not>" + cmp("PropertyIsEqualTo", "floor", "1") +
               cmp("PropertyIsEqualTo", "floor", "2") + "</fes:Not>");
  EXPECT_NE(std::string(e.what()).find("exactly one"), std::string::npos);
  e = error_of(
      "<fes:PropertyIsLike><fes:ValueReference>floor</fes:ValueReference><fes:Literal>1*</"
      "fes:Literal></fes:PropertyIsLike>");
  EXPECT_NE(std::string(e.what()).find("text property"), std::string::npos);
  e = error_of("");
  EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
}

TEST(WfsFilter, XmlAttacksAreRefused) {
  const std::string xxe =
      "<?xml version=\"1.0\"?><!DOCTYPE f [<!ENTITY x SYSTEM \"file:///etc/passwd\">]>"
      "<fes:Filter xmlns:fes=\"http://www.opengis.net/fes/2.0\">&x;</fes:Filter>";
  try {
    parse_xml(xxe, "filter");
    FAIL() << "a DOCTYPE was accepted";
  } catch (const WfsException& e) {
    EXPECT_EQ(e.code, "InvalidParameterValue");
    EXPECT_EQ(e.locator, "filter");
    EXPECT_NE(std::string(e.what()).find("DOCTYPE"), std::string::npos) << e.what();
  }
  const std::string laughs =
      "<!DOCTYPE l [<!ENTITY a \"aaaa\"><!ENTITY b \"&a;&a;&a;\">]><l>&b;</l>";
  try {
    parse_xml(laughs);
    FAIL() << "entities were accepted";
  } catch (const WfsException& e) {
    EXPECT_EQ(e.code, "OperationParsingFailed");
  }
  std::string deep;
  for (int i = 0; i < 100; ++i) deep += "<fes:Not>";
  EXPECT_THROW(parse_xml("<fes:Filter xmlns:fes=\"x\">" + deep), WfsException);
}

TEST(WfsSortBy, FormsAndErrors) {
  const auto& s = db::feature_schema(db::FeatureTable::steps);
  auto k = sort_keys("time DESC,index", s);
  ASSERT_EQ(k.size(), 2u);
  EXPECT_TRUE(k[0].descending);
  EXPECT_EQ(k[1].column, "index");
  EXPECT_FALSE(k[1].descending);
  k = sort_keys("traverse:t D, floor A", s);
  EXPECT_TRUE(k.at(0).descending);
  EXPECT_FALSE(k.at(1).descending);
  EXPECT_THROW(sort_keys("nope ASC", s), WfsException);
  EXPECT_THROW(sort_keys("t SIDEWAYS", s), WfsException);
}

}  // namespace
}  // namespace traverse::server
