#include "server/wfs/capabilities.hpp"

#include "api/json_writer.hpp"
#include "server/wfs/crs.hpp"
#include "server/wfs/request.hpp"
#include "server/wfs/xml_writer.hpp"

namespace traverse::server {
namespace {

constexpr const char* kTitle = "Traverse";
constexpr const char* kAbstract =
    "Pedestrian walks reconstructed step by step from raw sensor sessions (dead reckoning "
    "georeferenced with GNSS and control points): steps, trajectories, GNSS fixes, control points.";

std::string number(double v) {
  std::string s;
  api::JsonWriter::append_number(s, v);
  return s;
}

std::string corner(double a, double b) {
  return number(a) + " " + number(b);
}

const char* type_title(db::FeatureTable t) {
  switch (t) {
    case db::FeatureTable::steps:
      return "Steps (one point per step, altitude as Z)";
    case db::FeatureTable::trajectories:
      return "Trajectories (the whole walk of each session)";
    case db::FeatureTable::gnss_fixes:
      return "GNSS fixes with the screening verdict";
    case db::FeatureTable::control_points:
      return "Control points passed during each session";
  }
  return "";
}

std::array<double, 4> box_of(const WfsTypeInfo& t) {
  return t.extent.value_or(std::array<double, 4>{-180, -90, 180, 90});
}

void wgs84_box(XmlWriter& w, const std::array<double, 4>& b) {
  w.start("ows:WGS84BoundingBox")
      .element("ows:LowerCorner", corner(b[0], b[1]))
      .element("ows:UpperCorner", corner(b[2], b[3]))
      .end();
}

void ows_value_list(XmlWriter& w, const char* parameter,
                    std::initializer_list<const char*> values) {
  w.start("ows:Parameter").attr("name", parameter).start("ows:AllowedValues");
  for (const char* v : values) w.element("ows:Value", v);
  w.end().end();
}

void constraint(XmlWriter& w, const char* name, const char* value) {
  w.start("ows:Constraint").attr("name", name).start("ows:NoValues").end();
  w.element("ows:DefaultValue", value).end();
}

void dcp(XmlWriter& w, const std::string& url, bool post = true) {
  w.start("ows:DCP").start("ows:HTTP");
  w.start("ows:Get").attr("xlink:href", url + "?").end();
  if (post) w.start("ows:Post").attr("xlink:href", url).end();
  w.end().end();
}

void service_identification(XmlWriter& w, WfsVersion v) {
  w.start("ows:ServiceIdentification");
  w.element("ows:Title", kTitle).element("ows:Abstract", kAbstract);
  w.element("ows:ServiceType", "WFS");
  if (v == WfsVersion::v2_0_0) {
    for (const char* sv : {"2.0.0", "1.1.0", "1.0.0"}) w.element("ows:ServiceTypeVersion", sv);
  } else {
    w.element("ows:ServiceTypeVersion", "1.1.0");
  }
  w.element("ows:Fees", "NONE").element("ows:AccessConstraints", "NONE").end();
  w.start("ows:ServiceProvider").element("ows:ProviderName", kTitle).end();
}

const std::initializer_list<const char*> kFormats20 = {
    "application/gml+xml; version=3.2", "text/xml; subtype=gml/3.2", "text/xml; subtype=gml/3.1.1",
    "text/xml; subtype=gml/2.1.2", "application/json"};
const std::initializer_list<const char*> kFormats11 = {
    "text/xml; subtype=gml/3.1.1", "application/gml+xml; version=3.2",
    "text/xml; subtype=gml/2.1.2", "application/json"};

void comparison_operators(XmlWriter& w) {
  for (const char* op :
       {"PropertyIsEqualTo", "PropertyIsNotEqualTo", "PropertyIsLessThan",
        "PropertyIsLessThanOrEqualTo", "PropertyIsGreaterThan", "PropertyIsGreaterThanOrEqualTo",
        "PropertyIsLike", "PropertyIsNull", "PropertyIsBetween"})
    w.start("fes:ComparisonOperator").attr("name", op).end();
}

void operations_metadata_20(XmlWriter& w, const std::string& url) {
  w.start("ows:OperationsMetadata");
  w.start("ows:Operation").attr("name", "GetCapabilities");
  dcp(w, url);
  ows_value_list(w, "AcceptVersions", {"2.0.0", "1.1.0", "1.0.0"});
  ows_value_list(w, "AcceptFormats", {"text/xml"});
  ows_value_list(w, "Sections",
                 {"ServiceIdentification", "ServiceProvider", "OperationsMetadata",
                  "FeatureTypeList", "Filter_Capabilities"});
  w.end();
  w.start("ows:Operation").attr("name", "DescribeFeatureType");
  dcp(w, url);
  ows_value_list(w, "outputFormat",
                 {"application/gml+xml; version=3.2", "text/xml; subtype=gml/3.2"});
  w.end();
  w.start("ows:Operation").attr("name", "GetFeature");
  dcp(w, url);
  ows_value_list(w, "resultType", {"results", "hits"});
  w.start("ows:Parameter").attr("name", "outputFormat").start("ows:AllowedValues");
  for (const char* f : kFormats20) w.element("ows:Value", f);
  w.end().end();
  ows_value_list(w, "resolve", {"none", "local"});
  w.end();
  w.start("ows:Operation").attr("name", "ListStoredQueries");
  dcp(w, url);
  w.end();
  w.start("ows:Operation").attr("name", "DescribeStoredQueries");
  dcp(w, url);
  w.end();
  ows_value_list(w, "version", {"2.0.0", "1.1.0", "1.0.0"});
  constraint(w, "ImplementsBasicWFS", "TRUE");
  constraint(w, "ImplementsTransactionalWFS", "FALSE");
  constraint(w, "ImplementsLockingWFS", "FALSE");
  constraint(w, "KVPEncoding", "TRUE");
  constraint(w, "XMLEncoding", "TRUE");
  constraint(w, "SOAPEncoding", "FALSE");
  constraint(w, "ImplementsInheritance", "FALSE");
  constraint(w, "ImplementsRemoteResolve", "FALSE");
  constraint(w, "ImplementsResultPaging", "TRUE");
  constraint(w, "ImplementsStandardJoins", "FALSE");
  constraint(w, "ImplementsSpatialJoins", "FALSE");
  constraint(w, "ImplementsTemporalJoins", "FALSE");
  constraint(w, "ImplementsFeatureVersioning", "FALSE");
  constraint(w, "ManageStoredQueries", "FALSE");
  constraint(w, "CountDefault", std::to_string(kCountDefault).c_str());
  constraint(w, "PagingIsTransactionSafe", "FALSE");
  w.start("ows:Constraint").attr("name", "QueryExpressions").start("ows:AllowedValues");
  w.element("ows:Value", "wfs:Query").element("ows:Value", "wfs:StoredQuery").end().end();
  w.end();  // OperationsMetadata
}

// The wfs:FeatureType of each type, as 2.0 writes it (with keywords, its CRSs as DefaultCRS and
// OtherCRS) or 1.1 (DefaultSRS and OtherSRS); the CRSs are those the type offers (crs_offer.hpp).
void feature_types(XmlWriter& w, const std::vector<WfsTypeInfo>& types, WfsVersion v) {
  const bool v20 = v == WfsVersion::v2_0_0;
  for (const WfsTypeInfo& t : types) {
    w.start("wfs:FeatureType");
    w.element("wfs:Name", type_name(t.table)).element("wfs:Title", type_title(t.table));
    if (v20)
      w.start("ows:Keywords").element("ows:Keyword", std::string(db::to_string(t.table))).end();
    w.element(v20 ? "wfs:DefaultCRS" : "wfs:DefaultSRS", crs_urn(4326));
    for (std::size_t i = 1; i < t.crs.size(); ++i)
      w.element(v20 ? "wfs:OtherCRS" : "wfs:OtherSRS", crs_urn(t.crs[i]));
    w.start("wfs:OutputFormats");
    for (const char* f : v20 ? kFormats20 : kFormats11) w.element("wfs:Format", f);
    w.end();
    wgs84_box(w, box_of(t));
    w.end();
  }
}

void filter_capabilities_20(XmlWriter& w) {
  w.start("fes:Filter_Capabilities");
  w.start("fes:Conformance");
  for (const auto& [name, value] : std::initializer_list<std::pair<const char*, const char*>>{
           {"ImplementsQuery", "TRUE"},
           {"ImplementsAdHocQuery", "TRUE"},
           {"ImplementsFunctions", "FALSE"},
           {"ImplementsResourceId", "TRUE"},
           {"ImplementsMinStandardFilter", "TRUE"},
           {"ImplementsStandardFilter", "TRUE"},
           {"ImplementsMinSpatialFilter", "TRUE"},
           {"ImplementsSpatialFilter", "FALSE"},
           {"ImplementsMinTemporalFilter", "TRUE"},
           {"ImplementsTemporalFilter", "FALSE"},
           {"ImplementsVersionNav", "FALSE"},
           {"ImplementsSorting", "TRUE"},
           {"ImplementsExtendedOperators", "FALSE"},
           {"ImplementsMinimumXPath", "FALSE"},
           {"ImplementsSchemaElementFunc", "FALSE"}})
    constraint(w, name, value);
  w.end();
  w.start("fes:Id_Capabilities")
      .start("fes:ResourceIdentifier")
      .attr("name", "fes:ResourceId")
      .end()
      .end();
  w.start("fes:Scalar_Capabilities").start("fes:LogicalOperators").end();
  w.start("fes:ComparisonOperators");
  comparison_operators(w);
  w.end().end();
  w.start("fes:Spatial_Capabilities").start("fes:GeometryOperands");
  for (const char* g : {"gml:Envelope", "gml:Point", "gml:LineString", "gml:Polygon"})
    w.start("fes:GeometryOperand").attr("name", g).end();
  w.end().start("fes:SpatialOperators");
  for (const char* op : {"BBOX", "Intersects"})
    w.start("fes:SpatialOperator").attr("name", op).end();
  w.end().end();
  w.start("fes:Temporal_Capabilities").start("fes:TemporalOperands");
  for (const char* g : {"gml:TimePeriod", "gml:TimeInstant"})
    w.start("fes:TemporalOperand").attr("name", g).end();
  w.end().start("fes:TemporalOperators");
  for (const char* op : {"During", "After", "Before", "TEquals"})
    w.start("fes:TemporalOperator").attr("name", op).end();
  w.end().end();
  w.end();  // Filter_Capabilities
}

std::string capabilities_20(const std::string& url, const std::vector<WfsTypeInfo>& types) {
  XmlWriter w;
  w.start("wfs:WFS_Capabilities")
      .attr("version", "2.0.0")
      .attr("xmlns:wfs", "http://www.opengis.net/wfs/2.0")
      .attr("xmlns:ows", "http://www.opengis.net/ows/1.1")
      .attr("xmlns:fes", "http://www.opengis.net/fes/2.0")
      .attr("xmlns:gml", "http://www.opengis.net/gml/3.2")
      .attr("xmlns:xlink", "http://www.w3.org/1999/xlink")
      .attr("xmlns:xsi", "http://www.w3.org/2001/XMLSchema-instance")
      .attr("xmlns:traverse", kWfsNamespace)
      .attr("xsi:schemaLocation",
            "http://www.opengis.net/wfs/2.0 http://schemas.opengis.net/wfs/2.0/wfs.xsd");
  service_identification(w, WfsVersion::v2_0_0);
  operations_metadata_20(w, url);
  w.start("wfs:FeatureTypeList");
  feature_types(w, types, WfsVersion::v2_0_0);
  w.end();
  filter_capabilities_20(w);
  w.end();
  return w.take();
}

std::string capabilities_11(const std::string& url, const std::vector<WfsTypeInfo>& types) {
  XmlWriter w;
  w.start("wfs:WFS_Capabilities")
      .attr("version", "1.1.0")
      .attr("xmlns:wfs", "http://www.opengis.net/wfs")
      .attr("xmlns:ows", "http://www.opengis.net/ows")
      .attr("xmlns:ogc", "http://www.opengis.net/ogc")
      .attr("xmlns:gml", "http://www.opengis.net/gml")
      .attr("xmlns:xlink", "http://www.w3.org/1999/xlink")
      .attr("xmlns:xsi", "http://www.w3.org/2001/XMLSchema-instance")
      .attr("xmlns:traverse", kWfsNamespace)
      .attr("xsi:schemaLocation",
            "http://www.opengis.net/wfs http://schemas.opengis.net/wfs/1.1.0/wfs.xsd");
  service_identification(w, WfsVersion::v1_1_0);
  w.start("ows:OperationsMetadata");
  w.start("ows:Operation").attr("name", "GetCapabilities");
  dcp(w, url);
  ows_value_list(w, "AcceptVersions", {"1.1.0", "1.0.0", "2.0.0"});
  ows_value_list(w, "AcceptFormats", {"text/xml"});
  w.end();
  w.start("ows:Operation").attr("name", "DescribeFeatureType");
  dcp(w, url);
  ows_value_list(w, "outputFormat", {"text/xml; subtype=gml/3.1.1"});
  w.end();
  w.start("ows:Operation").attr("name", "GetFeature");
  dcp(w, url);
  ows_value_list(w, "resultType", {"results", "hits"});
  w.start("ows:Parameter").attr("name", "outputFormat").start("ows:AllowedValues");
  for (const char* f : kFormats11) w.element("ows:Value", f);
  w.end().end();
  w.end();
  w.start("ows:Constraint").attr("name", "DefaultMaxFeatures").start("ows:AllowedValues");
  w.element("ows:Value", std::to_string(kCountDefault)).end().end();
  w.end();
  w.start("wfs:FeatureTypeList");
  w.start("wfs:Operations").element("wfs:Operation", "Query").end();
  feature_types(w, types, WfsVersion::v1_1_0);
  w.end();
  w.start("ogc:Filter_Capabilities");
  w.start("ogc:Spatial_Capabilities").start("ogc:GeometryOperands");
  for (const char* g : {"gml:Envelope", "gml:Point", "gml:LineString", "gml:Polygon"})
    w.element("ogc:GeometryOperand", g);
  w.end().start("ogc:SpatialOperators");
  for (const char* op : {"BBOX", "Intersects"})
    w.start("ogc:SpatialOperator").attr("name", op).end();
  w.end().end();
  w.start("ogc:Scalar_Capabilities").start("ogc:LogicalOperators").end();
  w.start("ogc:ComparisonOperators");
  for (const char* op : {"EqualTo", "NotEqualTo", "LessThan", "GreaterThan", "LessThanEqualTo",
                         "GreaterThanEqualTo", "Like", "Between", "NullCheck"})
    w.element("ogc:ComparisonOperator", op);
  w.end().end();
  w.start("ogc:Id_Capabilities").start("ogc:EID").end().start("ogc:FID").end().end();
  w.end();
  w.end();
  return w.take();
}

std::string capabilities_10(const std::string& url, const std::vector<WfsTypeInfo>& types) {
  XmlWriter w;
  w.start("WFS_Capabilities")
      .attr("version", "1.0.0")
      .attr("xmlns", "http://www.opengis.net/wfs")
      .attr("xmlns:ogc", "http://www.opengis.net/ogc")
      .attr("xmlns:traverse", kWfsNamespace)
      .attr("xmlns:xsi", "http://www.w3.org/2001/XMLSchema-instance")
      .attr("xsi:schemaLocation",
            "http://www.opengis.net/wfs http://schemas.opengis.net/wfs/1.0.0/WFS-capabilities.xsd");
  w.start("Service").element("Name", "WFS").element("Title", kTitle).element("Abstract", kAbstract);
  w.element("Keywords", "traverse, pedestrian navigation, steps, trajectories");
  w.element("OnlineResource", url)
      .element("Fees", "NONE")
      .element("AccessConstraints", "NONE")
      .end();
  auto dcp10 = [&] {
    w.start("DCPType")
        .start("HTTP")
        .start("Get")
        .attr("onlineResource", url + "?")
        .end()
        .end()
        .end();
    w.start("DCPType").start("HTTP").start("Post").attr("onlineResource", url).end().end().end();
  };
  w.start("Capability").start("Request");
  w.start("GetCapabilities");
  dcp10();
  w.end();
  w.start("DescribeFeatureType").start("SchemaDescriptionLanguage").start("XMLSCHEMA").end().end();
  dcp10();
  w.end();
  w.start("GetFeature")
      .start("ResultFormat")
      .start("GML2")
      .end()
      .start("GML3")
      .end()
      .start("GEOJSON")
      .end()
      .end();
  dcp10();
  w.end();
  w.end().end();
  w.start("FeatureTypeList").start("Operations").start("Query").end().end();
  for (const WfsTypeInfo& t : types) {
    w.start("FeatureType");
    w.element("Name", type_name(t.table)).element("Title", type_title(t.table));
    w.element("Keywords", std::string(db::to_string(t.table)));
    w.element("SRS", "EPSG:4326");
    const auto b = box_of(t);
    w.start("LatLongBoundingBox")
        .attr("minx", number(b[0]))
        .attr("miny", number(b[1]))
        .attr("maxx", number(b[2]))
        .attr("maxy", number(b[3]))
        .end();
    w.end();
  }
  w.end();
  w.start("ogc:Filter_Capabilities");
  w.start("ogc:Spatial_Capabilities").start("ogc:Spatial_Operators");
  w.start("ogc:BBOX").end().start("ogc:Intersect").end().end().end();
  w.start("ogc:Scalar_Capabilities").start("ogc:Logical_Operators").end();
  w.start("ogc:Comparison_Operators")
      .start("ogc:Simple_Comparisons")
      .end()
      .start("ogc:Like")
      .end()
      .start("ogc:Between")
      .end()
      .start("ogc:NullCheck")
      .end()
      .end();
  w.end().end();
  w.end();
  return w.take();
}

}  // namespace

std::string capabilities_xml(WfsVersion v, const std::string& service_url,
                             const std::vector<WfsTypeInfo>& types) {
  switch (v) {
    case WfsVersion::v1_0_0:
      return capabilities_10(service_url, types);
    case WfsVersion::v1_1_0:
      return capabilities_11(service_url, types);
    case WfsVersion::v2_0_0:
      return capabilities_20(service_url, types);
  }
  return capabilities_20(service_url, types);
}

std::string list_stored_queries_xml(const std::vector<db::FeatureTable>& types) {
  XmlWriter w;
  w.start("wfs:ListStoredQueriesResponse")
      .attr("xmlns:wfs", "http://www.opengis.net/wfs/2.0")
      .attr("xmlns:traverse", kWfsNamespace);
  w.start("wfs:StoredQuery").attr("id", kGetFeatureById);
  w.element("wfs:Title", "Get feature by identifier");
  for (const auto t : types) w.element("wfs:ReturnFeatureType", type_name(t));
  w.end().end();
  return w.take();
}

std::string describe_stored_queries_xml(const std::vector<std::string>& ids) {
  for (const std::string& id : ids)
    if (id != kGetFeatureById)
      throw WfsException(
          "InvalidParameterValue", "STOREDQUERY_ID",
          "STOREDQUERY_ID: unknown stored query '" + id + "'; this server has " + kGetFeatureById);
  XmlWriter w;
  w.start("wfs:DescribeStoredQueriesResponse")
      .attr("xmlns:wfs", "http://www.opengis.net/wfs/2.0")
      .attr("xmlns:fes", "http://www.opengis.net/fes/2.0")
      .attr("xmlns:xs", "http://www.w3.org/2001/XMLSchema")
      .attr("xmlns:traverse", kWfsNamespace);
  w.start("wfs:StoredQueryDescription").attr("id", kGetFeatureById);
  w.element("wfs:Title", "Get feature by identifier");
  w.element("wfs:Abstract", "The feature whose gml:id is ID, e.g. steps.1; unknown ids give 404.");
  w.start("wfs:Parameter").attr("name", "ID").attr("type", "xs:string").end();
  w.start("wfs:QueryExpressionText")
      .attr("returnFeatureTypes", "")
      .attr("language", "urn:ogc:def:queryLanguage:OGC-WFS::WFSQueryExpression")
      .attr("isPrivate", "true")
      .end();
  w.end().end();
  return w.take();
}

}  // namespace traverse::server
