#include "server/wfs/xml.hpp"

#include <expat.h>

#include <algorithm>
#include <array>
#include <memory>

#include "base/ascii.hpp"
#include "server/wfs/exception.hpp"

namespace traverse::server {
namespace {

constexpr int kMaxDepth = 64;  // filters nest And/Or/Not; deeper is an attack, not a query

// The namespaces of what a WFS request holds (WFS 2.0 and 1.x, FES 2.0 and Filter 1.x, GML 3.2
// and 3.1/2, OWS 1.1/1.0/2.0), and the prefixes clients write for them.
constexpr std::array kRequestNamespaces = {
    "http://www.opengis.net/wfs/2.0", "http://www.opengis.net/wfs",
    "http://www.opengis.net/fes/2.0", "http://www.opengis.net/ogc",
    "http://www.opengis.net/gml/3.2", "http://www.opengis.net/gml",
    "http://www.opengis.net/ows/1.1", "http://www.opengis.net/ows",
    "http://www.opengis.net/ows/2.0"};
constexpr std::array kConventionalPrefixes = {"wfs", "fes", "ogc", "gml", "ows"};

// The elements of those vocabularies that the server reads, or refuses by name as unsupported
// (the spatial and temporal operators it lacks): what may come without a namespace.
constexpr std::array kRequestElements = {
    // WFS
    "GetCapabilities", "DescribeFeatureType", "GetFeature", "GetFeatureById", "ListStoredQueries",
    "DescribeStoredQueries", "GetPropertyValue", "Transaction", "LockFeature", "AcceptVersions",
    "Version", "Sections", "Section", "AcceptFormats", "OutputFormat", "TypeName", "StoredQueryId",
    "StoredQuery", "Parameter", "Query", "PropertyName",
    // FES / Filter
    "Filter", "ValueReference", "SortBy", "SortProperty", "SortOrder", "And", "Or", "Not",
    "PropertyIsEqualTo", "PropertyIsNotEqualTo", "PropertyIsLessThan",
    "PropertyIsLessThanOrEqualTo", "PropertyIsGreaterThan", "PropertyIsGreaterThanOrEqualTo",
    "PropertyIsBetween", "PropertyIsLike", "PropertyIsNull", "PropertyIsNil", "Literal",
    "LowerBoundary", "UpperBoundary", "Function", "ResourceId", "FeatureId", "GmlObjectId", "BBOX",
    "Intersects", "Disjoint", "Equals", "Touches", "Crosses", "Within", "Contains", "Overlaps",
    "DWithin", "Beyond", "Distance", "During", "After", "Before", "TEquals", "Begins", "BegunBy",
    "TContains", "EndedBy", "Ends", "Meets", "MetBy", "TOverlaps", "OverlappedBy", "AnyInteracts",
    // GML geometries and times
    "Envelope", "Box", "lowerCorner", "upperCorner", "pos", "posList", "coordinates", "coord", "X",
    "Y", "Z", "Point", "MultiPoint", "pointMember", "pointMembers", "LineString", "MultiLineString",
    "lineStringMember", "MultiCurve", "curveMember", "curveMembers", "Polygon", "MultiPolygon",
    "polygonMember", "MultiSurface", "surfaceMember", "surfaceMembers", "exterior", "interior",
    "outerBoundaryIs", "innerBoundaryIs", "LinearRing", "TimeInstant", "TimePeriod", "timePosition",
    "beginPosition", "endPosition", "begin", "end"};

template <std::size_t N>
bool listed(const std::array<const char*, N>& list, std::string_view s) {
  return std::any_of(list.begin(), list.end(), [&](const char* x) { return s == x; });
}

std::string shown(std::string_view s) {
  return std::string(s.substr(0, 80)) + (s.size() > 80 ? "…" : "");
}

struct Reader {
  XML_Parser parser = nullptr;
  XmlElement root;
  std::vector<XmlElement*> stack;
  std::string refused;  // why the document was refused, "" when fine
  bool have_root = false;
  bool request = false;  // parse_request_xml: the element cap and the namespaces apply
  std::size_t elements = 0;
  // xmlns declarations in scope (prefix, "" for the default; URI), and where those of each
  // open element begin.
  std::vector<std::pair<std::string, std::string>> bindings;
  std::vector<std::size_t> scope_starts;

  void refuse(std::string why) {
    if (refused.empty()) refused = std::move(why);
    XML_StopParser(parser, XML_FALSE);
  }

  const std::string* bound(std::string_view prefix) const {
    for (auto it = bindings.rbegin(); it != bindings.rend(); ++it)
      if (it->first == prefix) return &it->second;
    return nullptr;
  }

  // Why an element of a request is refused, "" when it belongs.
  std::string foreign(std::string_view qname) const {
    const auto colon = qname.find(':');
    const std::string_view prefix = colon == std::string_view::npos ? "" : qname.substr(0, colon);
    const std::string_view local = qname.substr(colon == std::string_view::npos ? 0 : colon + 1);
    const std::string at =
        "<" + shown(qname) + "> (line " + std::to_string(XML_GetCurrentLineNumber(parser)) + ")";
    if (const std::string* ns = bound(prefix); ns && !ns->empty()) {
      if (listed(kRequestNamespaces, *ns)) return "";
      return at + " is in the namespace '" + shown(*ns) +
             "'; a WFS request holds only WFS, FES, GML and OWS elements";
    }
    if (!prefix.empty() && !listed(kConventionalPrefixes, prefix))
      return at + ": the prefix '" + shown(prefix) + "' is not declared (xmlns:" + shown(prefix) +
             "=\"…\")";
    if (listed(kRequestElements, local)) return "";
    return at + " is not a WFS, FES, GML or OWS element";
  }
};

void XMLCALL on_start(void* data, const XML_Char* name, const XML_Char** atts) {
  auto* r = static_cast<Reader*>(data);
  if (!r->refused.empty()) return;
  if (static_cast<int>(r->stack.size()) >= kMaxDepth) {
    r->refuse("elements nested deeper than " + std::to_string(kMaxDepth));
    return;
  }
  if (r->request) {
    // Stopped here, before the tree grows any further: the rest of the body is never read.
    if (++r->elements > kMaxRequestElements) {
      r->refuse("more than " + std::to_string(kMaxRequestElements) +
                " XML elements (the most a WFS request may hold); parsing stopped at line " +
                std::to_string(XML_GetCurrentLineNumber(r->parser)));
      return;
    }
    r->scope_starts.push_back(r->bindings.size());
    for (int i = 0; atts[i]; i += 2) {
      const std::string_view n = atts[i];
      if (n == "xmlns") r->bindings.emplace_back("", atts[i + 1]);
      if (n.substr(0, 6) == "xmlns:") r->bindings.emplace_back(n.substr(6), atts[i + 1]);
    }
    if (std::string why = r->foreign(name); !why.empty()) {
      r->refuse(std::move(why));
      return;
    }
  }
  XmlElement* e = nullptr;
  if (r->stack.empty()) {
    r->have_root = true;
    e = &r->root;
  } else {
    r->stack.back()->children.emplace_back();
    e = &r->stack.back()->children.back();
  }
  e->qname = name;
  e->name = std::string(local_part(e->qname));
  e->line = static_cast<int>(XML_GetCurrentLineNumber(r->parser));
  for (int i = 0; atts[i]; i += 2) {
    const std::string_view n = atts[i];
    if (n == "xmlns" || n.substr(0, 6) == "xmlns:") continue;
    e->attributes.emplace_back(std::string(local_part(n)), atts[i + 1]);
  }
  r->stack.push_back(e);
}

void XMLCALL on_end(void* data, const XML_Char*) {
  auto* r = static_cast<Reader*>(data);
  if (r->stack.empty() || !r->refused.empty()) return;
  std::string& text = r->stack.back()->text;
  text = std::string(base::trim(text, base::kXmlSpace));
  r->stack.pop_back();
  if (r->request) {
    r->bindings.resize(r->scope_starts.back());
    r->scope_starts.pop_back();
  }
}

void XMLCALL on_text(void* data, const XML_Char* s, int len) {
  auto* r = static_cast<Reader*>(data);
  if (!r->stack.empty()) r->stack.back()->text.append(s, static_cast<std::size_t>(len));
}

void XMLCALL on_doctype(void* data, const XML_Char*, const XML_Char*, const XML_Char*, int) {
  static_cast<Reader*>(data)->refuse("a DOCTYPE is not accepted (no DTDs, no entities)");
}

void XMLCALL on_entity(void* data, const XML_Char* name, int, const XML_Char*, int, const XML_Char*,
                       const XML_Char*, const XML_Char*, const XML_Char*) {
  static_cast<Reader*>(data)->refuse(std::string("entity declaration '") + name +
                                     "' is not accepted");
}

int XMLCALL on_external(XML_Parser, const XML_Char*, const XML_Char*, const XML_Char* system_id,
                        const XML_Char*) {
  (void)system_id;
  return XML_STATUS_ERROR;  // never fetched
}

}  // namespace

std::string_view local_part(std::string_view q) {
  if (const auto brace = q.rfind('}'); brace != std::string_view::npos) q = q.substr(brace + 1);
  if (const auto colon = q.rfind(':'); colon != std::string_view::npos) q = q.substr(colon + 1);
  if (const auto slash = q.rfind('/'); slash != std::string_view::npos) q = q.substr(slash + 1);
  return q;
}

const std::string* XmlElement::attribute(std::string_view local) const {
  for (const auto& [n, v] : attributes)
    if (n == local) return &v;
  return nullptr;
}

const XmlElement* XmlElement::child(std::string_view local) const {
  for (const auto& c : children)
    if (c.name == local) return &c;
  return nullptr;
}

namespace {

XmlElement parse(std::string_view xml, const std::string& locator, bool request) {
  const std::string code = locator.empty() ? "OperationParsingFailed" : "InvalidParameterValue";
  const std::string where = locator.empty() ? "request body" : locator;
  std::unique_ptr<XML_ParserStruct, decltype(&XML_ParserFree)> parser(XML_ParserCreate("UTF-8"),
                                                                      &XML_ParserFree);
  if (!parser) throw WfsException("NoApplicableCode", locator, "cannot create an XML parser", 500);
  Reader r;
  r.parser = parser.get();
  r.request = request;
  XML_SetUserData(r.parser, &r);
  XML_SetElementHandler(r.parser, on_start, on_end);
  XML_SetCharacterDataHandler(r.parser, on_text);
  XML_SetStartDoctypeDeclHandler(r.parser, on_doctype);
  XML_SetEntityDeclHandler(r.parser, on_entity);
  XML_SetExternalEntityRefHandler(r.parser, on_external);
  XML_SetParamEntityParsing(r.parser, XML_PARAM_ENTITY_PARSING_NEVER);
  const bool ok =
      XML_Parse(r.parser, xml.data(), static_cast<int>(xml.size()), XML_TRUE) == XML_STATUS_OK;
  if (!r.refused.empty()) throw WfsException(code, locator, where + ": " + r.refused);
  if (!ok)
    throw WfsException(code, locator,
                       where + ": not well-formed XML at line " +
                           std::to_string(XML_GetCurrentLineNumber(r.parser)) + " column " +
                           std::to_string(XML_GetCurrentColumnNumber(r.parser)) + ": " +
                           XML_ErrorString(XML_GetErrorCode(r.parser)));
  if (!r.have_root) throw WfsException(code, locator, where + ": no XML element");
  return std::move(r.root);
}

}  // namespace

XmlElement parse_xml(std::string_view xml, const std::string& locator) {
  return parse(xml, locator, false);
}

XmlElement parse_request_xml(std::string_view xml, const std::string& locator) {
  return parse(xml, locator, true);
}

}  // namespace traverse::server
