#include "server/wfs/schema.hpp"

#include "server/wfs/request.hpp"
#include "server/wfs/xml_writer.hpp"

namespace traverse::server {

const char* xs_type(db::FeatureColumn::Type t) {
  switch (t) {
    case db::FeatureColumn::Type::integer:
      return "xs:long";
    case db::FeatureColumn::Type::real:
      return "xs:double";
    case db::FeatureColumn::Type::boolean:
      return "xs:boolean";
    case db::FeatureColumn::Type::datetime:
      return "xs:dateTime";
    case db::FeatureColumn::Type::text:
      return "xs:string";
  }
  return "xs:string";
}

std::string feature_type_xsd(WfsFormat gml, const std::vector<const db::FeatureSchema*>& types,
                             const std::string& base) {
  const bool v32 = gml == WfsFormat::gml32 || gml == WfsFormat::geojson;
  const bool v2 = gml == WfsFormat::gml2;
  const char* gml_ns = v32 ? "http://www.opengis.net/gml/3.2" : "http://www.opengis.net/gml";
  const std::string location = base + (v32  ? "/3.2.1/gml.xsd"
                                       : v2 ? "/2.1.2/feature.xsd"
                                            : "/3.1.1/base/gml.xsd");
  XmlWriter w;
  w.start("xs:schema")
      .attr("xmlns:xs", "http://www.w3.org/2001/XMLSchema")
      .attr("xmlns:gml", gml_ns)
      .attr("xmlns:traverse", kWfsNamespace)
      .attr("targetNamespace", kWfsNamespace)
      .attr("elementFormDefault", "qualified")
      .attr("version", "1.0");
  w.start("xs:import").attr("namespace", gml_ns).attr("schemaLocation", location).end();
  std::vector<std::string> type_names;  // kept alive while the writer refers to them
  type_names.reserve(types.size());
  for (const db::FeatureSchema* s : types) {
    const std::string name(db::to_string(s->table));
    type_names.push_back(name + "Type");
    w.start("xs:element")
        .attr("name", name)
        .attr("type", std::string(kWfsPrefix) + ":" + type_names.back())
        .attr("substitutionGroup", v32 ? "gml:AbstractFeature" : "gml:_Feature")
        .end();
    w.start("xs:complexType").attr("name", type_names.back());
    w.start("xs:complexContent").start("xs:extension").attr("base", "gml:AbstractFeatureType");
    w.start("xs:sequence");
    w.start("xs:element")
        .attr("name", s->geometry_column)
        // GML 3.2 dropped GML 2's LineStringPropertyType: a line is a curve there.
        .attr("type", s->geometry != db::GeometryKind::line_string_z ? "gml:PointPropertyType"
                      : v32                                          ? "gml:CurvePropertyType"
                                                                     : "gml:LineStringPropertyType")
        .attr("minOccurs", "0")
        .attr("maxOccurs", "1")
        .end();
    for (const db::FeatureColumn& col : s->columns) {
      w.start("xs:element").attr("name", col.name).attr("type", xs_type(col.type));
      w.attr("minOccurs", col.nullable ? "0" : "1").attr("maxOccurs", "1").end();
    }
    w.end().end().end().end();
  }
  w.end();
  return w.take();
}

}  // namespace traverse::server
