// WFS requests from KVP and XML POST bodies: names case-insensitive, TYPENAME and TYPENAMES,
// version negotiation, the errors with their OWS codes and locators.
#include <gtest/gtest.h>

#include "server/wfs/request.hpp"

namespace traverse::server {
namespace {

using Kvp = std::vector<std::pair<std::string, std::string>>;

WfsException error_of(const Kvp& kvp) {
  try {
    parse_kvp_request(kvp);
  } catch (const WfsException& e) {
    return e;
  }
  return WfsException("none", "", "no error");
}

TEST(WfsKvp, ParameterNamesAreCaseInsensitive) {
  const WfsRequest r = parse_kvp_request({{"sErViCe", "WFS"},
                                          {"Request", "GetFeature"},
                                          {"VERSION", "2.0.0"},
                                          {"typenames", "traverse:steps"},
                                          {"Count", "5"},
                                          {"startINDEX", "10"},
                                          {"resultType", "hits"}});
  EXPECT_EQ(r.operation, WfsOperation::get_feature);
  EXPECT_EQ(r.version, WfsVersion::v2_0_0);
  ASSERT_EQ(r.queries.size(), 1u);
  ASSERT_EQ(r.queries[0].tables.size(), 1u);
  EXPECT_EQ(r.queries[0].tables[0], db::FeatureTable::steps);
  EXPECT_EQ(r.count, 5);
  EXPECT_EQ(r.start_index, 10);
  EXPECT_TRUE(r.hits);
  EXPECT_EQ(r.format, WfsFormat::gml32);
}

TEST(WfsKvp, TypeNameAndTypeNamesWithOrWithoutPrefix) {
  const WfsRequest a = parse_kvp_request({{"SERVICE", "WFS"},
                                          {"REQUEST", "GetFeature"},
                                          {"VERSION", "1.1.0"},
                                          {"TYPENAME", "gnss_fixes"},
                                          {"MAXFEATURES", "7"}});
  EXPECT_EQ(a.queries.at(0).tables.at(0), db::FeatureTable::gnss_fixes);
  EXPECT_EQ(a.count, 7);
  EXPECT_EQ(a.format, WfsFormat::gml311);
  // QGIS sends both; several types; the 2.0 parenthesised form.
  const WfsRequest b =
      parse_kvp_request({{"SERVICE", "WFS"},
                         {"REQUEST", "GetFeature"},
                         {"TYPENAME", "traverse:steps"},
                         {"TYPENAMES", "(traverse:trajectories)(control_points)"}});
  ASSERT_EQ(b.queries.size(), 2u);
  EXPECT_EQ(b.queries[0].tables.at(0), db::FeatureTable::trajectories);
  EXPECT_EQ(b.queries[1].tables.at(0), db::FeatureTable::control_points);
  const WfsRequest d = parse_kvp_request({{"SERVICE", "WFS"},
                                          {"REQUEST", "DescribeFeatureType"},
                                          {"TYPENAME", "traverse:steps,traverse:gnss_fixes"}});
  ASSERT_EQ(d.types.size(), 2u);
  EXPECT_EQ(d.types[1], db::FeatureTable::gnss_fixes);
}

TEST(WfsKvp, VersionNegotiation) {
  auto caps = [](Kvp extra) {
    Kvp kvp = {{"SERVICE", "WFS"}, {"REQUEST", "GetCapabilities"}};
    kvp.insert(kvp.end(), extra.begin(), extra.end());
    return parse_kvp_request(kvp).version;
  };
  EXPECT_EQ(caps({}), WfsVersion::v2_0_0);
  EXPECT_EQ(caps({{"ACCEPTVERSIONS", "1.1.0,2.0.0"}}), WfsVersion::v1_1_0);
  EXPECT_EQ(caps({{"AcceptVersions", "3.0.0,1.0.0"}}), WfsVersion::v1_0_0);
  EXPECT_EQ(caps({{"VERSION", "1.1.0"}}), WfsVersion::v1_1_0);
  EXPECT_EQ(caps({{"VERSION", "9.9.9"}}), WfsVersion::v2_0_0);  // the highest we have
  const auto e =
      error_of({{"SERVICE", "WFS"}, {"REQUEST", "GetCapabilities"}, {"ACCEPTVERSIONS", "3.0.0"}});
  EXPECT_EQ(e.code, "VersionNegotiationFailed");
  const auto f = error_of({{"SERVICE", "WFS"},
                           {"REQUEST", "GetFeature"},
                           {"VERSION", "3.0.0"},
                           {"TYPENAMES", "steps"}});
  EXPECT_EQ(f.code, "InvalidParameterValue");
  EXPECT_EQ(f.locator, "version");
}

TEST(WfsKvp, ErrorsNameTheCodeAndParameter) {
  auto e = error_of({{"REQUEST", "GetCapabilities"}});
  EXPECT_EQ(e.code, "MissingParameterValue");
  EXPECT_EQ(e.locator, "service");
  e = error_of({{"SERVICE", "WMS"}, {"REQUEST", "GetCapabilities"}});
  EXPECT_EQ(e.code, "InvalidParameterValue");
  e = error_of({{"SERVICE", "WFS"}});
  EXPECT_EQ(e.locator, "request");
  e = error_of({{"SERVICE", "WFS"}, {"REQUEST", "Transaction"}});
  EXPECT_EQ(e.code, "OperationNotSupported");
  e = error_of({{"SERVICE", "WFS"}, {"REQUEST", "GetFeature"}, {"TYPENAMES", "traverse:nope"}});
  EXPECT_EQ(e.code, "InvalidParameterValue");
  EXPECT_EQ(e.locator, "typeNames");
  EXPECT_NE(std::string(e.what()).find("traverse:nope"), std::string::npos);
  e = error_of(
      {{"SERVICE", "WFS"}, {"REQUEST", "GetFeature"}, {"TYPENAMES", "steps"}, {"COUNT", "-1"}});
  EXPECT_EQ(e.locator, "count");
  e = error_of({{"SERVICE", "WFS"},
                {"REQUEST", "GetFeature"},
                {"TYPENAMES", "steps"},
                {"OUTPUTFORMAT", "shapezip"}});
  EXPECT_EQ(e.locator, "outputFormat");
  e = error_of({{"SERVICE", "WFS"}, {"REQUEST", "GetFeature"}});
  EXPECT_EQ(e.code, "MissingParameterValue");
  e = error_of({{"SERVICE", "WFS"}, {"REQUEST", "GetFeature"}, {"STOREDQUERY_ID", "urn:x:other"}});
  EXPECT_EQ(e.locator, "STOREDQUERY_ID");
}

TEST(WfsKvp, OutputFormatsAsClientsWriteThem) {
  const auto v2 = WfsVersion::v2_0_0;
  EXPECT_EQ(parse_output_format("application/gml+xml; version=3.2", v2), WfsFormat::gml32);
  EXPECT_EQ(parse_output_format("application/gml xml; version=3.2", v2), WfsFormat::gml32);
  EXPECT_EQ(parse_output_format("text/xml; subtype=gml/3.2", v2), WfsFormat::gml32);
  EXPECT_EQ(parse_output_format("text/xml; subtype=gml/3.1.1", v2), WfsFormat::gml311);
  EXPECT_EQ(parse_output_format("GML2", v2), WfsFormat::gml2);
  EXPECT_EQ(parse_output_format("application/json", v2), WfsFormat::geojson);
  EXPECT_EQ(parse_output_format("text/xml", WfsVersion::v1_1_0), WfsFormat::gml311);
  EXPECT_FALSE(parse_output_format("application/zip", v2));
}

TEST(WfsKvp, StoredQueryAndResourceIdAndVendorSession) {
  const WfsRequest r = parse_kvp_request({{"service", "WFS"},
                                          {"request", "GetFeature"},
                                          {"storedquery_id", kGetFeatureById},
                                          {"id", "steps.12"},
                                          {"SESSION", "abc"}});
  EXPECT_EQ(r.stored_query_id, kGetFeatureById);
  EXPECT_EQ(r.feature_id, "steps.12");
  EXPECT_EQ(r.session_id, "abc");
  const WfsRequest ids = parse_kvp_request(
      {{"service", "WFS"}, {"request", "GetFeature"}, {"RESOURCEID", "steps.1,gnss_fixes.2"}});
  ASSERT_EQ(ids.queries.size(), 1u);
  EXPECT_TRUE(ids.queries[0].tables.empty());  // the types come from the ids
  EXPECT_EQ(ids.queries[0].resource_ids.size(), 2u);
  const auto id = parse_feature_id("traverse:gnss_fixes.42");
  ASSERT_TRUE(id);
  EXPECT_EQ(id->first, db::FeatureTable::gnss_fixes);
  EXPECT_EQ(id->second, 42);
  EXPECT_FALSE(parse_feature_id("steps.x"));
  EXPECT_FALSE(parse_feature_id("nope.1"));
}

TEST(WfsXmlRequest, GetFeatureWithQueryFilterAndSortBy) {
  const WfsRequest r = parse_xml_request(R"(<?xml version="1.0"?>
<wfs:GetFeature service="WFS" version="2.0.0" count="3" startIndex="1" resultType="results"
    outputFormat="application/json" xmlns:wfs="http://www.opengis.net/wfs/2.0"
    xmlns:fes="http://www.opengis.net/fes/2.0">
  <wfs:Query typeNames="traverse:steps" srsName="EPSG:2056">
    <fes:Filter><fes:PropertyIsEqualTo><fes:ValueReference>motion</fes:ValueReference>
      <fes:Literal>forward</fes:Literal></fes:PropertyIsEqualTo></fes:Filter>
    <fes:SortBy><fes:SortProperty><fes:ValueReference>t</fes:ValueReference>
      <fes:SortOrder>DESC</fes:SortOrder></fes:SortProperty></fes:SortBy>
  </wfs:Query>
</wfs:GetFeature>)");
  EXPECT_EQ(r.operation, WfsOperation::get_feature);
  EXPECT_FALSE(r.from_kvp);
  EXPECT_EQ(r.count, 3);
  EXPECT_EQ(r.start_index, 1);
  EXPECT_EQ(r.format, WfsFormat::geojson);
  ASSERT_EQ(r.queries.size(), 1u);
  EXPECT_EQ(r.queries[0].srs_name, "EPSG:2056");
  ASSERT_TRUE(r.queries[0].filter);
  EXPECT_EQ(r.queries[0].filter->children.at(0).name, "PropertyIsEqualTo");
  EXPECT_EQ(r.queries[0].sort_by, "t DESC");
}

TEST(WfsXmlRequest, CapabilitiesStoredQueryAndErrors) {
  const WfsRequest caps = parse_xml_request(
      R"(<GetCapabilities service="WFS" xmlns="http://www.opengis.net/wfs/2.0"
      xmlns:ows="http://www.opengis.net/ows/1.1"><ows:AcceptVersions><ows:Version>1.1.0</ows:Version>
      </ows:AcceptVersions></GetCapabilities>)");
  EXPECT_EQ(caps.version, WfsVersion::v1_1_0);
  const WfsRequest byid = parse_xml_request(
      R"(<wfs:GetFeature service="WFS" version="2.0.0" xmlns:wfs="http://www.opengis.net/wfs/2.0">
      <wfs:StoredQuery id="urn:ogc:def:query:OGC-WFS::GetFeatureById">
      <wfs:Parameter name="ID">trajectories.1</wfs:Parameter></wfs:StoredQuery></wfs:GetFeature>)");
  EXPECT_EQ(byid.feature_id, "trajectories.1");
  try {
    parse_xml_request("<wfs:Transaction service=\"WFS\" version=\"2.0.0\"/>");
    FAIL() << "Transaction accepted";
  } catch (const WfsException& e) {
    EXPECT_EQ(e.code, "OperationNotSupported");
  }
  try {
    parse_xml_request("<GetFeature service=\"WFS\"><Query typeNames=\"steps\">");
    FAIL() << "truncated XML accepted";
  } catch (const WfsException& e) {
    EXPECT_EQ(e.code, "OperationParsingFailed");
    EXPECT_NE(std::string(e.what()).find("line 1"), std::string::npos) << e.what();
  }
}

Kvp get_steps(Kvp extra) {
  Kvp kvp = {{"SERVICE", "WFS"}, {"REQUEST", "GetFeature"}, {"TYPENAMES", "traverse:steps"}};
  kvp.insert(kvp.end(), extra.begin(), extra.end());
  return kvp;
}

using Names = std::vector<std::string>;

TEST(WfsPropertyName, KvpListWithOrWithoutPrefixAndStarMeansAll) {
  const WfsRequest r =
      parse_kvp_request(get_steps({{"propertyName", "traverse:length_m, motion,geom"}}));
  ASSERT_EQ(r.queries.size(), 1u);
  EXPECT_EQ(r.queries[0].property_names, (Names{"length_m", "motion", "geom"}));
  EXPECT_TRUE(parse_kvp_request(get_steps({})).queries.at(0).property_names.empty());
  EXPECT_TRUE(
      parse_kvp_request(get_steps({{"PROPERTYNAME", "*"}})).queries.at(0).property_names.empty());
  EXPECT_TRUE(parse_kvp_request(get_steps({{"PROPERTYNAME", "length_m,traverse:*"}}))
                  .queries.at(0)
                  .property_names.empty());
  // An XPath step from the type ("traverse:steps/traverse:motion") names the property too.
  EXPECT_EQ(parse_kvp_request(get_steps({{"PROPERTYNAME", "traverse:steps/traverse:motion"}}))
                .queries.at(0)
                .property_names,
            Names{"motion"});
}

TEST(WfsPropertyName, PerQueryListsInParentheses) {
  const WfsRequest r =
      parse_kvp_request({{"SERVICE", "WFS"},
                         {"REQUEST", "GetFeature"},
                         {"TYPENAMES", "(traverse:steps)(traverse:trajectories)"},
                         {"PROPERTYNAME", "(length_m) (distance_m,traverse:geom)"}});
  ASSERT_EQ(r.queries.size(), 2u);
  EXPECT_EQ(r.queries[0].property_names, Names{"length_m"});
  EXPECT_EQ(r.queries[1].property_names, (Names{"distance_m", "geom"}));
  // One list for several queries applies to each; "()" asks for everything.
  const WfsRequest one = parse_kvp_request({{"SERVICE", "WFS"},
                                            {"REQUEST", "GetFeature"},
                                            {"TYPENAMES", "(steps)(gnss_fixes)"},
                                            {"PROPERTYNAME", "session_id"}});
  EXPECT_EQ(one.queries.at(1).property_names, Names{"session_id"});
  const WfsRequest empty = parse_kvp_request({{"SERVICE", "WFS"},
                                              {"REQUEST", "GetFeature"},
                                              {"TYPENAMES", "(steps)(gnss_fixes)"},
                                              {"PROPERTYNAME", "()(h_acc_m)"}});
  EXPECT_TRUE(empty.queries.at(0).property_names.empty());
  EXPECT_EQ(empty.queries.at(1).property_names, Names{"h_acc_m"});
}

TEST(WfsPropertyName, ErrorsNameTheParameterAndTheProperty) {
  auto e = error_of(get_steps({{"PROPERTYNAME", "length_m,colour"}}));
  EXPECT_EQ(e.code, "InvalidParameterValue");
  EXPECT_EQ(e.locator, "propertyName");
  EXPECT_NE(std::string(e.what()).find("'colour'"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("traverse:steps: geom, session_id"), std::string::npos)
      << e.what();
  // A property of another type is not one of this one's.
  e = error_of(get_steps({{"PROPERTYNAME", "distance_m"}}));
  EXPECT_EQ(e.locator, "propertyName");
  e = error_of({{"SERVICE", "WFS"},
                {"REQUEST", "GetFeature"},
                {"TYPENAMES", "(steps)(trajectories)"},
                {"PROPERTYNAME", "(length_m)(distance_m)(motion)"}});
  EXPECT_EQ(e.locator, "propertyName");
  EXPECT_NE(std::string(e.what()).find("3 lists for 2 typeNames groups"), std::string::npos);
  for (const char* bad : {"(length_m", "(length_m)motion", "((length_m))", "(length_m)(t"}) {
    e = error_of(get_steps({{"PROPERTYNAME", bad}}));
    EXPECT_EQ(e.locator, "propertyName") << bad;
    EXPECT_NE(std::string(e.what()).find("parentheses"), std::string::npos) << bad << e.what();
  }
  e = error_of(get_steps({{"PROPERTYNAME", "traverse:"}}));
  EXPECT_NE(std::string(e.what()).find("names no property"), std::string::npos) << e.what();
  e = error_of(get_steps({{"PROPERTYNAME", "steps) OR (1=1"}}));
  EXPECT_EQ(e.code, "InvalidParameterValue");
}

TEST(WfsPropertyName, GetFeatureByIdAndResourceIdTakeTheTypeFromTheId) {
  const WfsRequest sent = parse_kvp_request({{"SERVICE", "WFS"},
                                             {"REQUEST", "GetFeature"},
                                             {"STOREDQUERY_ID", kGetFeatureById},
                                             {"ID", "steps.3"},
                                             {"PROPERTYNAME", "motion"}});
  EXPECT_EQ(sent.queries.at(0).property_names, Names{"motion"});
  const WfsRequest not_sent =
      parse_kvp_request({{"SERVICE", "WFS"}, {"REQUEST", "GetFeatureById"}, {"ID", "steps.3"}});
  EXPECT_TRUE(not_sent.queries.at(0).property_names.empty());
  const WfsRequest ids = parse_kvp_request({{"SERVICE", "WFS"},
                                            {"REQUEST", "GetFeature"},
                                            {"RESOURCEID", "trajectories.1"},
                                            {"PROPERTYNAME", "distance_m"}});
  EXPECT_EQ(ids.queries.at(0).property_names, Names{"distance_m"});
  EXPECT_EQ(error_of({{"SERVICE", "WFS"},
                      {"REQUEST", "GetFeature"},
                      {"STOREDQUERY_ID", kGetFeatureById},
                      {"ID", "steps.3"},
                      {"PROPERTYNAME", "distance_m"}})
                .locator,
            "propertyName");
}

TEST(WfsPropertyName, XmlQueryPropertyNamesIn20And10) {
  const WfsRequest v2 = parse_xml_request(R"(<wfs:GetFeature service="WFS" version="2.0.0"
    xmlns:wfs="http://www.opengis.net/wfs/2.0" xmlns:fes="http://www.opengis.net/fes/2.0">
  <wfs:Query typeNames="traverse:steps">
    <wfs:PropertyName>traverse:motion</wfs:PropertyName>
    <wfs:PropertyName>length_m</wfs:PropertyName>
    <fes:SortBy><fes:SortProperty><fes:ValueReference>t</fes:ValueReference>
      </fes:SortProperty></fes:SortBy>
  </wfs:Query>
  <wfs:Query typeNames="traverse:trajectories"/>
</wfs:GetFeature>)");
  ASSERT_EQ(v2.queries.size(), 2u);
  EXPECT_EQ(v2.queries[0].property_names, (Names{"motion", "length_m"}));
  EXPECT_TRUE(v2.queries[1].property_names.empty());
  // 1.0: ogc:PropertyName; those inside the filter and the sort are not selections.
  const WfsRequest v1 = parse_xml_request(R"(<wfs:GetFeature service="WFS" version="1.0.0"
    xmlns:wfs="http://www.opengis.net/wfs" xmlns:ogc="http://www.opengis.net/ogc">
  <wfs:Query typeName="traverse:gnss_fixes">
    <ogc:PropertyName>traverse:geom</ogc:PropertyName>
    <ogc:PropertyName>accepted</ogc:PropertyName>
    <ogc:Filter><ogc:PropertyIsEqualTo><ogc:PropertyName>reason</ogc:PropertyName>
      <ogc:Literal>ok</ogc:Literal></ogc:PropertyIsEqualTo></ogc:Filter>
  </wfs:Query>
</wfs:GetFeature>)");
  EXPECT_EQ(v1.queries.at(0).property_names, (Names{"geom", "accepted"}));
  try {
    parse_xml_request(R"(<wfs:GetFeature service="WFS" version="1.1.0"
    xmlns:wfs="http://www.opengis.net/wfs"><wfs:Query typeName="traverse:steps">
    <wfs:PropertyName>motion</wfs:PropertyName>
    <wfs:PropertyName>colour</wfs:PropertyName></wfs:Query></wfs:GetFeature>)");
    FAIL() << "an unknown property accepted";
  } catch (const WfsException& e) {
    EXPECT_EQ(e.code, "InvalidParameterValue");
    EXPECT_EQ(e.locator, "PropertyName");
    EXPECT_NE(std::string(e.what()).find("line 4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'colour'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace traverse::server
