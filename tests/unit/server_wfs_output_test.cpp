// What the WFS writes: capabilities (parsed back with expat), the XSD, GML 3.2 / 3.1.1 / 2 and
// GeoJSON for a point and a line string in both axis orders and a projected CRS, exception
// reports, and the speed of encoding a page of steps.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>

#include "server/crs_offer.hpp"
#include "server/wfs/capabilities.hpp"
#include "server/wfs/crs.hpp"
#include "server/wfs/getfeature.hpp"
#include "server/wfs/schema.hpp"
#include "server/wfs/xml.hpp"
#include "server/wfs/xml_writer.hpp"

namespace traverse::server {
namespace {

int count_elements(const XmlElement& e, std::string_view name) {
  int n = e.name == name ? 1 : 0;
  for (const auto& c : e.children) n += count_elements(c, name);
  return n;
}

const XmlElement* find(const XmlElement& e, const std::function<bool(const XmlElement&)>& pred) {
  if (pred(e)) return &e;
  for (const auto& c : e.children)
    if (const XmlElement* f = find(c, pred)) return f;
  return nullptr;
}

std::vector<WfsTypeInfo> four_types() {
  std::vector<WfsTypeInfo> t;
  for (auto table : {db::FeatureTable::steps, db::FeatureTable::trajectories,
                     db::FeatureTable::gnss_fixes, db::FeatureTable::control_points})
    t.push_back({table, std::array<double, 4>{6.63, 46.51, 6.64, 46.52}, {4326, 3857, 2056}});
  t[3].extent.reset();
  return t;
}

TEST(WfsCapabilities, Version200HasTheConstraintsAndTypes) {
  const std::string xml =
      capabilities_xml(WfsVersion::v2_0_0, "https://gis.example/traverse/wfs", four_types());
  const XmlElement root = parse_xml(xml);
  EXPECT_EQ(root.qname, "wfs:WFS_Capabilities");
  EXPECT_EQ(*root.attribute("version"), "2.0.0");
  EXPECT_EQ(count_elements(root, "FeatureType"), 4);
  auto constraint = [&](const char* name) -> std::string {
    const XmlElement* c = find(root, [&](const XmlElement& e) {
      return e.name == "Constraint" && e.attribute("name") && *e.attribute("name") == name;
    });
    return c && c->child("DefaultValue") ? c->child("DefaultValue")->text : "(absent)";
  };
  EXPECT_EQ(constraint("ImplementsBasicWFS"), "TRUE");
  EXPECT_EQ(constraint("ImplementsTransactionalWFS"), "FALSE");
  EXPECT_EQ(constraint("ImplementsResultPaging"), "TRUE");
  EXPECT_EQ(constraint("KVPEncoding"), "TRUE");
  EXPECT_EQ(constraint("ManageStoredQueries"), "FALSE");
  EXPECT_EQ(constraint("CountDefault"), "10000");
  EXPECT_EQ(constraint("ImplementsSorting"), "TRUE");
  EXPECT_EQ(constraint("ImplementsResourceId"), "TRUE");
  EXPECT_EQ(constraint("ImplementsMinSpatialFilter"), "TRUE");
  EXPECT_EQ(xml.find("Transaction\""), std::string::npos);  // no Transaction operation
  // Every DCP href is the public URL.
  int hrefs = 0;
  std::function<void(const XmlElement&)> walk = [&](const XmlElement& e) {
    if (const std::string* h = e.attribute("href")) {
      ++hrefs;
      EXPECT_EQ(h->rfind("https://gis.example/traverse/wfs", 0), 0u) << *h;
    }
    for (const auto& c : e.children) walk(c);
  };
  walk(root);
  EXPECT_GE(hrefs, 10);
  EXPECT_NE(xml.find("<wfs:Name>traverse:steps</wfs:Name>"), std::string::npos);
  EXPECT_NE(xml.find("<wfs:OtherCRS>urn:ogc:def:crs:EPSG::2056</wfs:OtherCRS>"), std::string::npos);
  EXPECT_NE(xml.find("<ows:LowerCorner>6.63 46.51</ows:LowerCorner>"), std::string::npos);
  EXPECT_NE(xml.find("<ows:LowerCorner>-180 -90</ows:LowerCorner>"), std::string::npos);  // empty
  EXPECT_NE(xml.find("<fes:SpatialOperator name=\"BBOX\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<ows:Value>hits</ows:Value>"), std::string::npos);
  EXPECT_NE(xml.find("<ows:Value>application/json</ows:Value>"), std::string::npos);
}

TEST(WfsCapabilities, Versions110And100AndStoredQueriesAreWellFormed) {
  const XmlElement v11 =
      parse_xml(capabilities_xml(WfsVersion::v1_1_0, "http://h/wfs", four_types()));
  EXPECT_EQ(*v11.attribute("version"), "1.1.0");
  EXPECT_EQ(count_elements(v11, "DefaultSRS"), 4);
  const XmlElement v10 =
      parse_xml(capabilities_xml(WfsVersion::v1_0_0, "http://h/wfs", four_types()));
  EXPECT_EQ(*v10.attribute("version"), "1.0.0");
  EXPECT_EQ(count_elements(v10, "LatLongBoundingBox"), 4);
  const XmlElement list = parse_xml(list_stored_queries_xml({db::FeatureTable::steps}));
  EXPECT_EQ(*list.child("StoredQuery")->attribute("id"), kGetFeatureById);
  EXPECT_NO_THROW(parse_xml(describe_stored_queries_xml({kGetFeatureById})));
  EXPECT_THROW(describe_stored_queries_xml({"urn:nope"}), WfsException);
}

TEST(WfsSchema, OneSelfContainedXsdWithConcreteGeometryTypes) {
  const std::vector<const db::FeatureSchema*> types = {
      &db::feature_schema(db::FeatureTable::steps),
      &db::feature_schema(db::FeatureTable::trajectories)};
  const std::string xsd = feature_type_xsd(WfsFormat::gml32, types);
  const XmlElement root = parse_xml(xsd);
  EXPECT_EQ(*root.attribute("targetNamespace"), "http://traverse.example/ns");
  EXPECT_EQ(count_elements(root, "complexType"), 2);
  EXPECT_NE(
      xsd.find(
          "name=\"steps\" type=\"traverse:stepsType\" substitutionGroup=\"gml:AbstractFeature\""),
      std::string::npos);
  EXPECT_NE(xsd.find("type=\"gml:PointPropertyType\""), std::string::npos);
  // GML 3.2 has no LineStringPropertyType: a line is a curve (GML 3.1.1 and 2 keep the name).
  EXPECT_NE(xsd.find("type=\"gml:CurvePropertyType\""), std::string::npos);
  EXPECT_EQ(xsd.find("LineStringPropertyType"), std::string::npos);
  EXPECT_NE(feature_type_xsd(WfsFormat::gml311, types).find("type=\"gml:LineStringPropertyType\""),
            std::string::npos);
  EXPECT_NE(xsd.find("<xs:element name=\"time\" type=\"xs:dateTime\" minOccurs=\"0\""),
            std::string::npos);
  EXPECT_NE(xsd.find("<xs:element name=\"index\" type=\"xs:long\" minOccurs=\"1\""),
            std::string::npos);
  EXPECT_NE(xsd.find("<xs:element name=\"disturbed\" type=\"xs:boolean\""), std::string::npos);
  const std::string gml2 = feature_type_xsd(WfsFormat::gml2, types);
  EXPECT_NE(gml2.find("substitutionGroup=\"gml:_Feature\""), std::string::npos);
  EXPECT_NE(gml2.find("2.1.2/feature.xsd"), std::string::npos);
}

db::FeatureRow step_row() {
  db::FeatureRow r;
  r.fid = 7;
  const auto& s = db::feature_schema(db::FeatureTable::steps);
  r.values.resize(s.columns.size());
  r.values[0] = std::string("sess<&>");
  r.values[1] = std::int64_t{6};
  r.values[2] = 3.5;
  r.values[3] = std::string("2026-06-01T09:00:26.589Z");
  r.values[9] = std::int64_t{1};  // disturbed
  r.coordinates = {{6.632310229123, 46.519707712345, 500.0049}};
  return r;
}

TEST(WfsGml, PointIn32LatLonWithEscapedValuesAndNullsLeftOut) {
  EncodeOptions o;
  FeatureEncoder enc(o);
  enc.add(db::feature_schema(db::FeatureTable::steps), step_row());
  const std::string& m = enc.members();
  EXPECT_NE(m.find("<traverse:steps gml:id=\"steps.7\">"), std::string::npos) << m;
  EXPECT_NE(m.find("<gml:Point gml:id=\"steps.7.geom\" srsName=\"urn:ogc:def:crs:EPSG::4326\">"
                   "<gml:pos srsDimension=\"3\">46.519707712 6.632310229 500.005</gml:pos>"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("<traverse:session_id>sess&lt;&amp;&gt;</traverse:session_id>"),
            std::string::npos);
  EXPECT_NE(m.find("<traverse:disturbed>true</traverse:disturbed>"), std::string::npos);
  EXPECT_EQ(m.find("<traverse:floor>"), std::string::npos);  // NULL: left out
  CollectionInfo info;
  info.matched = 20;
  info.returned = 1;
  info.next = "http://h/wfs?a=1&STARTINDEX=1";
  info.timestamp = "2026-06-01T09:00:00Z";
  const XmlElement doc = parse_xml(feature_collection(WfsFormat::gml32, info, m));
  EXPECT_EQ(*doc.attribute("numberMatched"), "20");
  EXPECT_EQ(*doc.attribute("numberReturned"), "1");
  EXPECT_EQ(*doc.attribute("next"), "http://h/wfs?a=1&STARTINDEX=1");
  EXPECT_EQ(count_elements(doc, "member"), 1);
}

TEST(WfsGml, LineStringIn311LonLatAnd2AndProjected) {
  db::FeatureRow line;
  line.fid = 1;
  line.values.resize(db::feature_schema(db::FeatureTable::trajectories).columns.size());
  line.coordinates = {{6.6, 46.5, 1}, {6.7, 46.6, 2}};
  EncodeOptions o;
  o.format = WfsFormat::gml311;
  o.srs_name = "EPSG:4326";
  o.northing_first = false;
  FeatureEncoder enc(o);
  enc.add(db::feature_schema(db::FeatureTable::trajectories), line);
  EXPECT_NE(
      enc.members().find("<gml:featureMember><traverse:trajectories gml:id=\"trajectories.1\">"),
      std::string::npos);
  EXPECT_NE(
      enc.members().find("<gml:posList srsDimension=\"3\">6.6 46.5 1 6.7 46.6 2</gml:posList>"),
      std::string::npos)
      << enc.members();
  o.format = WfsFormat::gml2;
  FeatureEncoder enc2(o);
  enc2.add(db::feature_schema(db::FeatureTable::trajectories), line);
  EXPECT_NE(enc2.members().find("fid=\"trajectories.1\""), std::string::npos);
  EXPECT_NE(enc2.members().find(">6.6,46.5,1 6.7,46.6,2</gml:coordinates>"), std::string::npos)
      << enc2.members();
  // LV95, easting first, millimetres.
  const CrsMapper lv95(2056);
  o.format = WfsFormat::gml32;
  o.srs_name = crs_urn(2056);
  o.mapper = &lv95;
  FeatureEncoder enc3(o);
  db::FeatureRow bern;
  bern.fid = 2;
  bern.values.resize(db::feature_schema(db::FeatureTable::control_points).columns.size());
  const auto origin = lv95.forward(7.438632495, 46.951082877);
  bern.coordinates = {{7.438632495, 46.951082877, 0}};
  enc3.add(db::feature_schema(db::FeatureTable::control_points), bern);
  EXPECT_NEAR(origin[0], 2600000, 1.0);
  EXPECT_NEAR(origin[1], 1200000, 1.0);
  EXPECT_NE(enc3.members().find("<gml:pos srsDimension=\"2\">2600000"), std::string::npos)
      << enc3.members();
}

TEST(WfsGeoJson, FeatureCollectionWithTypedProperties) {
  EncodeOptions o;
  o.format = WfsFormat::geojson;
  FeatureEncoder enc(o);
  enc.add(db::feature_schema(db::FeatureTable::steps), step_row());
  enc.add(db::feature_schema(db::FeatureTable::steps), step_row());
  const std::string& m = enc.members();
  EXPECT_NE(m.find("{\"type\":\"Feature\",\"id\":\"steps.7\",\"geometry\":{\"type\":\"Point\","
                   "\"coordinates\":[6.632310229,46.519707712,500.005]}"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("\"disturbed\":true"), std::string::npos);
  EXPECT_NE(m.find("\"floor\":null"), std::string::npos);
  EXPECT_NE(m.find("\"index\":6"), std::string::npos);
  CollectionInfo info;
  info.matched = 2;
  info.returned = 2;
  const std::string doc = feature_collection(WfsFormat::geojson, info, m);
  EXPECT_EQ(
      doc.rfind("{\"type\":\"FeatureCollection\",\"numberMatched\":2,\"numberReturned\":2", 0), 0u);
}

// The names of a GML feature element's children, in document order.
std::vector<std::string> child_names(const XmlElement& feature) {
  std::vector<std::string> out;
  for (const auto& c : feature.children) out.push_back(c.name);
  return out;
}

db::FeatureRow step_row_with_values() {
  db::FeatureRow r = step_row();
  r.values[4] = 0.75;                     // length_m
  r.values[5] = 1.8;                      // frequency_hz
  r.values[8] = std::string("backward");  // motion
  return r;
}

using Names = std::vector<std::string>;

TEST(WfsPropertySelection, NamedPlusMandatoryGeometryOnlyWhenNamed) {
  const auto& s = db::feature_schema(db::FeatureTable::steps);
  const PropertySelection all = select_properties(s, {});
  EXPECT_TRUE(all.geometry);
  for (std::size_t i = 0; i < s.columns.size(); ++i) EXPECT_TRUE(all.column(i)) << i;
  const PropertySelection some = select_properties(s, {"motion", "length_m"});
  EXPECT_FALSE(some.geometry);
  Names written;
  for (std::size_t i = 0; i < s.columns.size(); ++i)
    if (some.column(i)) written.push_back(s.columns[i].name);
  // Schema order, whatever the order asked; session_id, index and t are minOccurs=1.
  EXPECT_EQ(written, (Names{"session_id", "index", "t", "length_m", "motion"}));
  const PropertySelection geom = select_properties(s, {"geom"});
  EXPECT_TRUE(geom.geometry);
  EXPECT_FALSE(geom.column(3));  // time
  EXPECT_TRUE(geom.column(1));   // index
  // "fid" is not a property: the id is written anyway, and only the mandatory columns with it.
  const PropertySelection fid = select_properties(s, {"fid"});
  EXPECT_FALSE(fid.geometry);
  EXPECT_FALSE(fid.column(4));
}

TEST(WfsPropertySelection, GmlOfEveryVersionWritesOnlyTheSelection) {
  const auto& s = db::feature_schema(db::FeatureTable::steps);
  const PropertySelection sel = select_properties(s, {"motion", "length_m"});
  for (const WfsFormat f : {WfsFormat::gml32, WfsFormat::gml311, WfsFormat::gml2}) {
    EncodeOptions o;
    o.format = f;
    FeatureEncoder enc(o);
    enc.add(s, step_row_with_values(), sel);
    CollectionInfo info;
    info.matched = info.returned = 1;
    const XmlElement doc = parse_xml(feature_collection(f, info, enc.members()));
    const XmlElement* feature =
        find(doc, [](const XmlElement& e) { return e.qname == "traverse:steps"; });
    ASSERT_TRUE(feature) << enc.members();
    EXPECT_EQ(child_names(*feature), (Names{"session_id", "index", "t", "length_m", "motion"}))
        << enc.members();
    EXPECT_TRUE(feature->attribute(f == WfsFormat::gml2 ? "fid" : "id"));
    EXPECT_EQ(enc.members().find("gml:Point"), std::string::npos);
    // With the geometry named it comes first, as the schema has it.
    FeatureEncoder with_geom(o);
    with_geom.add(s, step_row_with_values(), select_properties(s, {"motion", "geom"}));
    const XmlElement doc2 = parse_xml(feature_collection(f, info, with_geom.members()));
    const XmlElement* f2 =
        find(doc2, [](const XmlElement& e) { return e.qname == "traverse:steps"; });
    ASSERT_TRUE(f2);
    EXPECT_EQ(child_names(*f2), (Names{"geom", "session_id", "index", "t", "motion"}));
  }
}

TEST(WfsPropertySelection, GeoJsonWritesOnlyTheSelectionAndANullGeometry) {
  const auto& s = db::feature_schema(db::FeatureTable::steps);
  EncodeOptions o;
  o.format = WfsFormat::geojson;
  FeatureEncoder enc(o);
  enc.add(s, step_row_with_values(), select_properties(s, {"length_m", "motion"}));
  const std::string& m = enc.members();
  EXPECT_EQ(m,
            "{\"type\":\"Feature\",\"id\":\"steps.7\",\"geometry\":null,\"properties\":{"
            "\"session_id\":\"sess<&>\",\"index\":6,\"t\":3.5,\"length_m\":0.75,"
            "\"motion\":\"backward\"}}");
  FeatureEncoder bare(o);
  bare.add_bare(s, step_row_with_values(), select_properties(s, {"geom"}));
  EXPECT_NE(bare.members().find("\"geometry\":{\"type\":\"Point\""), std::string::npos);
  EXPECT_EQ(bare.members().find("\"time\""), std::string::npos) << bare.members();
  EXPECT_EQ(bare.members().find("\"length_m\""), std::string::npos);
  // No selection: everything, as before.
  FeatureEncoder every(o);
  every.add(s, step_row_with_values());
  EXPECT_NE(every.members().find("\"frequency_hz\":1.8"), std::string::npos);
  EXPECT_NE(every.members().find("\"floor\":null"), std::string::npos);
}

TEST(WfsCrs, AxisOrderPerForm) {
  auto order = [](const char* s) {
    const auto c = parse_crs_name(s);
    EXPECT_TRUE(c) << s;
    return c ? c->northing_first : false;
  };
  EXPECT_FALSE(order("EPSG:4326"));
  EXPECT_TRUE(order("urn:ogc:def:crs:EPSG::4326"));
  EXPECT_TRUE(order("urn:x-ogc:def:crs:EPSG:4326"));
  EXPECT_TRUE(order("http://www.opengis.net/def/crs/EPSG/0/4326"));
  EXPECT_FALSE(order("http://www.opengis.net/gml/srs/epsg.xml#4326"));
  EXPECT_FALSE(order("urn:ogc:def:crs:OGC:1.3:CRS84"));
  EXPECT_FALSE(order("urn:ogc:def:crs:EPSG::2056"));
  EXPECT_FALSE(order("urn:ogc:def:crs:EPSG::3857"));
  EXPECT_FALSE(order("http://www.opengis.net/def/crs/EPSG/0/32632"));
  EXPECT_TRUE(order("urn:ogc:def:crs:EPSG::31466"));  // Gauss-Krüger: northing first in EPSG
  EXPECT_EQ(parse_crs_name("urn:ogc:def:crs:EPSG::2056")->epsg, 2056);
  EXPECT_FALSE(parse_crs_name("EPSG:abc"));
  EXPECT_FALSE(parse_crs_name("WGS84"));
  EXPECT_EQ(
      offered_crs({"EPSG:4326", "EPSG:3857", "UTM"}, std::array<double, 4>{6.6, 46.5, 6.7, 46.6}),
      (std::vector<int>{4326, 3857, 32632}));
  EXPECT_EQ(offered_crs({"UTM", "bogus"}, std::nullopt), std::vector<int>{4326});
}

TEST(WfsException, ReportsPerVersion) {
  const WfsException e("InvalidParameterValue", "typeNames", "typeNames: unknown 'x<'");
  const Response r2 = wfs_exception_response(WfsVersion::v2_0_0, e);
  EXPECT_EQ(r2.status, 400);
  const XmlElement doc = parse_xml(r2.body);
  EXPECT_EQ(doc.qname, "ows:ExceptionReport");
  EXPECT_EQ(*doc.child("Exception")->attribute("exceptionCode"), "InvalidParameterValue");
  EXPECT_EQ(*doc.child("Exception")->attribute("locator"), "typeNames");
  EXPECT_EQ(doc.child("Exception")->child("ExceptionText")->text, "typeNames: unknown 'x<'");
  const Response r1 =
      wfs_exception_response(WfsVersion::v1_0_0, WfsException("NotFound", "ID", "no feature", 404));
  EXPECT_EQ(r1.status, 404);
  EXPECT_EQ(parse_xml(r1.body).name, "ServiceExceptionReport");
}

TEST(WfsGml, ThousandStepsEncodeFast) {
  const auto& s = db::feature_schema(db::FeatureTable::steps);
  db::FeatureRow row = step_row();
  for (std::size_t i = 4; i < row.values.size(); ++i)
    if (std::holds_alternative<std::monostate>(row.values[i]))
      row.values[i] = s.columns[i].type == db::FeatureColumn::Type::text
                          ? db::FeatureValue(std::string("forward"))
                          : db::FeatureValue(1.2345678901234);
  EncodeOptions o;
  const auto start = std::chrono::steady_clock::now();
  FeatureEncoder enc(o);
  for (int i = 0; i < 1000; ++i) {
    row.fid = i + 1;
    enc.add(s, row);
  }
  CollectionInfo info;
  info.matched = info.returned = 1000;
  const std::string doc = feature_collection(WfsFormat::gml32, info, enc.members());
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("encode_ms", std::to_string(ms));
  std::printf("1000 steps as GML 3.2: %.2f ms, %zu bytes\n", ms, doc.size());
  EXPECT_LT(ms, 100.0);  // Debug/ASan builds; a release build takes ~1 ms
  EXPECT_EQ(count_elements(parse_xml(doc), "member"), 1000);
}

TEST(XmlWriter, EscapesAndClosesEmptyElements) {
  XmlWriter w;
  w.start("a").attr("q", "\"<&>\n").start("b").end().text("x<y").end();
  EXPECT_EQ(w.out(),
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<a "
            "q=\"&quot;&lt;&amp;&gt;&#10;\"><b/>x&lt;y</a>");
  std::string out;
  XmlWriter::append_escaped(out,
                            std::string("a\x01"
                                        "b"),
                            false);
  EXPECT_EQ(out, "ab");  // a control character XML 1.0 forbids
}

}  // namespace
}  // namespace traverse::server
