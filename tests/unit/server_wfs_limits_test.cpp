// What a WFS request may hold before anything runs: the filter's terms, spatial operators,
// nesting and ids; the XML's elements and namespaces; the (query, type) pairs of a GetFeature.
// Each refusal names the limit and what was found.
#include <gtest/gtest.h>

#include <string>

#include "server/wfs/filter.hpp"
#include "server/wfs/request.hpp"
#include "server/wfs/xml.hpp"

namespace traverse::server {
namespace {

const std::string kFes =
    "xmlns:fes=\"http://www.opengis.net/fes/2.0\" xmlns:gml=\"http://www.opengis.net/gml/3.2\"";

FilterContext steps_context() {
  FilterContext c;
  c.schema = &db::feature_schema(db::FeatureTable::steps);
  c.default_crs = CrsName{4326, true};
  return c;
}

std::string box() {
  return "<fes:BBOX><fes:ValueReference>geom</fes:ValueReference><gml:Envelope>"
         "<gml:lowerCorner>46.5 6.5</gml:lowerCorner><gml:upperCorner>46.6 6.6</gml:upperCorner>"
         "</gml:Envelope></fes:BBOX>";
}

std::string equal(int i) {
  return "<fes:PropertyIsEqualTo><fes:ValueReference>index</fes:ValueReference><fes:Literal>" +
         std::to_string(i) + "</fes:Literal></fes:PropertyIsEqualTo>";
}

// The message of the WfsException the filter throws, "" when it is accepted.
std::string refusal(const std::string& inner, std::string* code = nullptr) {
  try {
    filter_from_xml(
        parse_request_xml("<fes:Filter " + kFes + ">" + inner + "</fes:Filter>", "filter"),
        steps_context());
  } catch (const WfsException& e) {
    if (code) *code = e.code;
    EXPECT_EQ(e.locator, "filter");
    EXPECT_EQ(e.status, 400);
    return e.what();
  }
  return "";
}

std::string any_of(int n, std::string (*term)(int)) {
  std::string s = "<fes:Or>";
  for (int i = 0; i < n; ++i) s += term(i);
  return s + "</fes:Or>";
}

TEST(WfsFilterLimits, SpatialOperators) {
  EXPECT_EQ(refusal(any_of(kMaxSpatialTerms, [](int) { return box(); })), "");
  std::string code;
  const std::string why = refusal(any_of(900, [](int) { return box(); }), &code);
  EXPECT_EQ(code, "OperationProcessingFailed");
  EXPECT_NE(why.find("900 spatial operators"), std::string::npos) << why;
  EXPECT_NE(why.find("at most 16"), std::string::npos) << why;
  // Unsupported ones count too: the limit is said before "not supported".
  std::string within;
  for (int i = 0; i < 17; ++i) within += "<fes:Within/>";
  EXPECT_NE(refusal("<fes:And>" + within + "</fes:And>").find("17 spatial"), std::string::npos);
}

TEST(WfsFilterLimits, TermsAndNesting) {
  EXPECT_EQ(refusal(any_of(kMaxFilterTerms - 1, equal)), "");  // the Or is a term
  const std::string why = refusal(any_of(1001, equal));
  EXPECT_NE(why.find("1002 terms"), std::string::npos) << why;
  EXPECT_NE(why.find("at most 500"), std::string::npos) << why;
  auto nested = [](int levels) {
    std::string f = equal(0);
    for (int i = 0; i < levels; ++i) f = "<fes:Not>" + f + "</fes:Not>";
    return f;
  };
  EXPECT_EQ(refusal(nested(kMaxFilterNesting)), "");
  EXPECT_NE(refusal(nested(kMaxFilterNesting + 1)).find("nest 17 deep; at most 16"),
            std::string::npos);
}

TEST(WfsFilterLimits, ResourceIds) {
  std::string ids;
  for (std::size_t i = 0; i <= kMaxResourceIds; ++i)
    ids += "<fes:ResourceId rid=\"steps." + std::to_string(i + 1) + "\"/>";
  // Past the element cap already: the parser says so first.
  EXPECT_NE(refusal(ids).find("more than 10000 XML elements"), std::string::npos);
  std::vector<std::string> list(kMaxResourceIds + 1, "steps.1");
  try {
    resource_filter(list, db::FeatureTable::steps, "resourceId");
    ADD_FAILURE() << "10,001 ids were taken";
  } catch (const WfsException& e) {
    EXPECT_EQ(e.locator, "resourceId");
    EXPECT_NE(std::string(e.what()).find("10001 feature ids; at most 10000"), std::string::npos);
  }
  list.pop_back();
  EXPECT_EQ(resource_filter(list, db::FeatureTable::steps, "resourceId").ids.size(),
            kMaxResourceIds);
}

TEST(WfsFilterLimits, LikePatternsAndSortKeys) {
  const std::string like =
      "<fes:PropertyIsLike wildCard=\"*\" singleChar=\"?\" escapeChar=\"\\\"><fes:ValueReference>"
      "motion</fes:ValueReference><fes:Literal>" +
      std::string(1001, 'a') + "</fes:Literal></fes:PropertyIsLike>";
  EXPECT_NE(refusal(like).find("1001 characters; at most 1000"), std::string::npos);
  std::string keys;
  for (int i = 0; i < 3000; ++i) keys += "index,";
  EXPECT_EQ(sort_keys(keys + "t DESC", db::feature_schema(db::FeatureTable::steps)).size(), 2u);
}

WfsException request_error(const std::string& body) {
  try {
    parse_xml_request(body);
  } catch (const WfsException& e) {
    return e;
  }
  return WfsException("none", "", "accepted");
}

const std::string kWfs = "xmlns:wfs=\"http://www.opengis.net/wfs/2.0\"";

TEST(WfsXmlLimits, ElementsPastTheCapStopTheParse) {
  std::string names;
  for (std::size_t i = 0; i < kMaxRequestElements; ++i)
    names += "<wfs:PropertyName>geom</wfs:PropertyName>";
  const auto e =
      request_error("<wfs:GetFeature service=\"WFS\" version=\"2.0.0\" " + kWfs +
                    "><wfs:Query typeNames=\"steps\">" + names + "</wfs:Query></wfs:GetFeature>");
  EXPECT_EQ(e.code, "OperationParsingFailed");
  EXPECT_NE(std::string(e.what()).find("more than 10000 XML elements"), std::string::npos)
      << e.what();
  // The server's own documents are read whole (parse_xml, for the tests).
  EXPECT_EQ(parse_xml("<a>" + names + "</a>").children.size(), kMaxRequestElements);
}

TEST(WfsXmlLimits, OnlyWfsVocabulary) {
  auto e = request_error("<wfs:GetFeature " + kWfs + "><x/></wfs:GetFeature>");
  EXPECT_EQ(e.code, "OperationParsingFailed");
  EXPECT_NE(std::string(e.what()).find("<x> (line 1) is not a WFS, FES, GML or OWS element"),
            std::string::npos)
      << e.what();
  e = request_error("<wfs:GetFeature " + kWfs +
                    "><e:q xmlns:e=\"http://example.org/e\"/></wfs:GetFeature>");
  EXPECT_NE(std::string(e.what()).find("<e:q> (line 1) is in the namespace 'http://example.org/e'"),
            std::string::npos)
      << e.what();
  e = request_error("<GetFeature xmlns=\"http://example.org/e\"/>");
  EXPECT_NE(std::string(e.what()).find("http://example.org/e"), std::string::npos);
  e = request_error("<my:GetFeature/>");
  EXPECT_NE(std::string(e.what()).find("the prefix 'my' is not declared"), std::string::npos);
  // A declaration holds inside its element only.
  e = request_error("<wfs:GetFeature " + kWfs +
                    "><wfs:Query typeNames=\"steps\"><fes:Filter xmlns:fes=\"urn:x\"/></wfs:Query>"
                    "<fes:Filter/></wfs:GetFeature>");
  EXPECT_NE(std::string(e.what()).find("'urn:x'"), std::string::npos) << e.what();
  // What clients send: namespaced, un-namespaced, undeclared usual prefixes, a default one.
  for (const std::string& ok :
       {"<wfs:GetFeature service=\"WFS\" " + kWfs +
            "><wfs:Query typeNames=\"steps\"/></wfs:GetFeature>",
        std::string("<GetFeature service=\"WFS\"><Query typeNames=\"steps\"><Filter>"
                    "<ResourceId rid=\"steps.1\"/></Filter></Query></GetFeature>"),
        std::string("<wfs:GetFeature service=\"WFS\"><wfs:Query typeNames=\"steps\"><fes:Filter>"
                    "<fes:ResourceId rid=\"steps.1\"/></fes:Filter></wfs:Query></wfs:GetFeature>"),
        std::string("<GetFeature service=\"WFS\" xmlns=\"http://www.opengis.net/wfs\" "
                    "version=\"1.1.0\"><Query typeName=\"steps\"><Filter xmlns="
                    "\"http://www.opengis.net/ogc\"><FeatureId fid=\"steps.1\"/></Filter></Query>"
                    "</GetFeature>")})
    EXPECT_EQ(request_error(ok).code, "none") << ok << ": " << request_error(ok).what();
  // In a KVP FILTER, with its code and locator.
  try {
    parse_request_xml("<Filter><Not><Wat/></Not></Filter>", "filter");
    ADD_FAILURE() << "<Wat> was taken";
  } catch (const WfsException& x) {
    EXPECT_EQ(x.code, "InvalidParameterValue");
    EXPECT_EQ(x.locator, "filter");
    EXPECT_NE(std::string(x.what()).find("<Wat>"), std::string::npos);
  }
}

TEST(WfsRequestLimits, QueryPartsPerGetFeature) {
  std::string names = "traverse:steps";
  for (std::size_t i = 1; i < kMaxQueryParts; ++i) names += ",traverse:steps";
  auto kvp = [&](const std::string& n) {
    return parse_kvp_request({{"SERVICE", "WFS"}, {"REQUEST", "GetFeature"}, {"TYPENAMES", n}});
  };
  EXPECT_EQ(kvp(names).queries.at(0).tables.size(), kMaxQueryParts);
  try {
    kvp(names + ",traverse:steps");
    ADD_FAILURE() << "nine parts were taken";
  } catch (const WfsException& e) {
    EXPECT_EQ(e.code, "OperationProcessingFailed");
    EXPECT_NE(std::string(e.what()).find("more than 8 queries"), std::string::npos) << e.what();
  }
  std::string queries;
  for (std::size_t i = 0; i <= kMaxQueryParts; ++i) queries += "<wfs:Query typeNames=\"steps\"/>";
  EXPECT_EQ(
      request_error("<wfs:GetFeature service=\"WFS\" " + kWfs + ">" + queries + "</wfs:GetFeature>")
          .code,
      "OperationProcessingFailed");
}

}  // namespace
}  // namespace traverse::server
